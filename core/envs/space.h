// Observation and action spaces, Gymnasium's Box and Discrete.
#ifndef XRL_CORE_ENVS_SPACE_H_
#define XRL_CORE_ENVS_SPACE_H_

#include <span>
#include <vector>

namespace xrl::envs {

// A float32 box: one closed interval [low[i], high[i]] per dimension; bounds may be infinite.
// Invariant: low.size() == high.size() and low[i] <= high[i].
struct BoxSpace {
  std::vector<float> low;
  std::vector<float> high;

  int dim() const { return static_cast<int>(low.size()); }
  // True when x has dim() entries, none NaN, each within its bounds.
  bool Contains(std::span<const float> x) const;
};

// Actions 0 .. n-1.
struct DiscreteSpace {
  int n = 0;

  bool Contains(int action) const { return action >= 0 && action < n; }
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_SPACE_H_
