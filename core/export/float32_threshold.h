// The float32 form of a split threshold: exported models compare float32 observations with float32
// constants, and must decide exactly as xrl's double comparison does.
#ifndef XRL_CORE_EXPORT_FLOAT32_THRESHOLD_H_
#define XRL_CORE_EXPORT_FLOAT32_THRESHOLD_H_

namespace xrl::exports {

// The largest float32 that is <= `threshold`. For every float32 x (infinities included, NaN
// excluded), (x <= Float32AtMost(t)) == (static_cast<double>(x) <= t): any float32 <= t is <= the
// largest one, and the largest is itself <= t. Above FLT_MAX (finite) that is FLT_MAX, below
// -FLT_MAX it is -inf; infinities map to themselves and NaN to NaN.
float Float32AtMost(double threshold);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_FLOAT32_THRESHOLD_H_
