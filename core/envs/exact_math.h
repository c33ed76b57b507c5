// Math helpers whose results must match Gymnasium's (golden/SPEC.md §0).
#ifndef XRL_CORE_ENVS_EXACT_MATH_H_
#define XRL_CORE_ENVS_EXACT_MATH_H_

namespace xrl::envs {

// The C library's pow(v, 2.0). Not always equal to v*v (glibc's pow is not correctly rounded);
// called through an opaque pointer so the compiler cannot fold it into a product.
double LibmSquare(double v);

// v rounded to the nearest float32 value, as a double (numpy's astype(float32)). Opaque to the
// optimiser: GCC 12's SLP vectoriser drops the double(float(x)) round trip when two such
// conversions are stored side by side.
double RoundToFloat32(double v);

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_EXACT_MATH_H_
