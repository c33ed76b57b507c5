// Shortest round-trip decimal form of a double.
#ifndef XRL_CORE_UTIL_SHORTEST_DOUBLE_H_
#define XRL_CORE_UTIL_SHORTEST_DOUBLE_H_

#include <string>

namespace xrl::util {

// The shortest decimal that parses back (strtod, from_chars) to exactly `v`, always with a '.' or
// an exponent ("1.0", "0.1", "1e-05"); "inf", "-inf" or "nan" for non-finite values.
std::string ShortestDouble(double v);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_SHORTEST_DOUBLE_H_
