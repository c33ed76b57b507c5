// Locates files under tests/testdata/ for tests, independent of the working directory.
#ifndef XRL_TESTS_TESTDATA_PATH_H_
#define XRL_TESTS_TESTDATA_PATH_H_

#include <stdlib.h>

#include <filesystem>
#include <string>

namespace xrl::testing {

// A new, empty directory under the system temp dir, unique across processes (mkdtemp), so tests
// running in parallel never share one. The caller removes it.
inline std::filesystem::path MakeTempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) return {};
  return pattern;
}

// XRL_TESTDATA_DIR is set by tests/CMakeLists.txt to the absolute tests/testdata path.
inline std::string TestDataPath(const std::string& relative) {
  return std::string(XRL_TESTDATA_DIR) + "/" + relative;
}

}  // namespace xrl::testing

#endif  // XRL_TESTS_TESTDATA_PATH_H_
