// Locates files under tests/testdata/ for tests, independent of the working directory.
#ifndef XRL_TESTS_TESTDATA_PATH_H_
#define XRL_TESTS_TESTDATA_PATH_H_

#include <string>

namespace xrl::testing {

// XRL_TESTDATA_DIR is set by tests/CMakeLists.txt to the absolute tests/testdata path.
inline std::string TestDataPath(const std::string& relative) {
  return std::string(XRL_TESTDATA_DIR) + "/" + relative;
}

}  // namespace xrl::testing

#endif  // XRL_TESTS_TESTDATA_PATH_H_
