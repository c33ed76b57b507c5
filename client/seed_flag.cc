#include "client/seed_flag.h"

#include <string_view>

namespace xrl::client {

CLI::Option* AddSeedFlag(CLI::App* cmd, uint64_t* seed, const std::string& what,
                         const std::string& flag) {
  const CLI::Validator digits(
      [](std::string& value) -> std::string {
        if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos) {
          return "a seed is a decimal integer 0..2^64-1, got '" + value + "'";
        }
        // strtoull, which CLI11 converts with, saturates instead of failing.
        constexpr std::string_view kMax = "18446744073709551615";
        if (value.size() > kMax.size() || (value.size() == kMax.size() && value > kMax)) {
          return "a seed is at most 2^64-1 = " + std::string(kMax) + ", got '" + value + "'";
        }
        return "";
      },
      "0..2^64-1");
  return cmd->add_option(flag, *seed, what + " (0..2^64-1)")->check(digits);
}

}  // namespace xrl::client
