// Number formatting shared by the report's captions and tables.
#ifndef XRL_CORE_REPORT_FORMAT_H_
#define XRL_CORE_REPORT_FORMAT_H_

#include <string>

namespace xrl::report {

// `v` with exactly `decimals` digits after the point, rounded as printf does: Fixed(1.0 / 3, 2) ==
// "0.33".
std::string Fixed(double v, int decimals);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_FORMAT_H_
