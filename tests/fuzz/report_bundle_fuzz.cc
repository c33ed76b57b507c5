// Report bundles as `xrlctl report download` receives them from a server it need not trust: each
// input is written into a fresh directory, and everything written must stay inside it (no path
// outside, no symlink followed); then the directory is removed.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "client/report_bundle.h"

namespace {

namespace fs = std::filesystem;

void Check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("xrl-bundle-fuzz-" + std::to_string(getpid()));
    fs::create_directories(p / "out");
    return p;
  }();
  const fs::path out = root / "out" / "bundle";
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::create_directories(out);
  const std::string bundle(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<std::vector<std::string>> written =
      xrl::client::WriteReportBundle(bundle, out.string());
  if (written.ok()) {
    for (const std::string& f : *written) {
      const fs::path p = fs::weakly_canonical(out / f);
      const std::string rel = p.lexically_relative(fs::canonical(out)).string();
      Check(!rel.empty() && rel.rfind("..", 0) != 0);
      Check(fs::is_regular_file(fs::symlink_status(p)));
    }
  }
  // Nothing beside the bundle's directory: a name that escaped would land in root/out or root.
  for (const fs::directory_entry& e : fs::directory_iterator(root / "out")) {
    Check(e.path().filename() == "bundle");
  }
  for (const fs::directory_entry& e : fs::directory_iterator(root)) {
    Check(e.path().filename() == "out");
  }
  fs::remove_all(out, ec);
  return 0;
}
