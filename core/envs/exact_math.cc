#include "core/envs/exact_math.h"

#include <cmath>

namespace xrl::envs {
namespace {

// volatile: GCC and Clang rewrite pow(x, 2.0) into x*x at -O1 and above, even without fast-math.
double (*volatile g_pow)(double, double) = &std::pow;

}  // namespace

double LibmSquare(double v) { return g_pow(v, 2.0); }

double RoundToFloat32(double v) {
  const volatile float rounded = static_cast<float>(v);
  return static_cast<double>(rounded);
}

}  // namespace xrl::envs
