#include "core/export/float32_threshold.h"

#include <cmath>
#include <limits>

namespace xrl::exports {

float Float32AtMost(double threshold) {
  constexpr float kMax = std::numeric_limits<float>::max();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (std::isnan(threshold)) return std::numeric_limits<float>::quiet_NaN();
  if (threshold == std::numeric_limits<double>::infinity()) return kInf;
  // Out of float32's range the conversion below would be undefined: settle the ends here.
  if (threshold >= static_cast<double>(kMax)) return kMax;
  if (threshold < -static_cast<double>(kMax)) return -kInf;
  // Round to nearest, then step down once if that went above: the result is the float at or
  // just below `threshold`.
  float f = static_cast<float>(threshold);
  if (static_cast<double>(f) > threshold) f = std::nextafter(f, -kInf);
  return f;
}

}  // namespace xrl::exports
