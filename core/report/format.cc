#include "core/report/format.h"

#include "absl/strings/str_format.h"

namespace xrl::report {

std::string Fixed(double v, int decimals) { return absl::StrFormat("%.*f", decimals, v); }

}  // namespace xrl::report
