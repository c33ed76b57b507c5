#include "client/tune_flags.h"

#include <string>

#include "absl/strings/numbers.h"
#include "core/tune/tune_tree.h"

namespace xrl::client {

CLI::Option* AddExhaustiveGridFlag(CLI::App* cmd, int32_t* grid) {
  const CLI::Validator in_range(
      [](std::string& value) -> std::string {
        tune::TuneOptions options;
        // Not an int32: left to CLI11's conversion, which refuses it too.
        if (!absl::SimpleAtoi(value, &options.exhaustive_grid)) return "";
        const absl::Status valid = options.Validate();
        return valid.ok() ? "" : std::string(valid.message());
      },
      "0 or 4..64");
  return cmd
      ->add_option("--exhaustive-grid", *grid,
                   "tune: thresholds per feature of the exhaustive depth-2 search whose best tree "
                   "is a second start (depth-2 MountainCar-v0 only), 0 (off) or 4..64 (default 8)")
      ->check(in_range);
}

}  // namespace xrl::client
