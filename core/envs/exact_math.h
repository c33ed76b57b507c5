// Math helpers whose results must match Gymnasium's (golden/SPEC.md §0).
#ifndef XRL_CORE_ENVS_EXACT_MATH_H_
#define XRL_CORE_ENVS_EXACT_MATH_H_

namespace xrl::envs {

// The C library's pow(v, 2.0). Not always equal to v*v (glibc's pow is not correctly rounded);
// called through an opaque pointer so the compiler cannot fold it into a product.
double LibmSquare(double v);

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_EXACT_MATH_H_
