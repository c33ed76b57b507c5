// Readable oblique splits: each split's weights and threshold rounded to the fewest significant
// digits that leave the tree's decisions on a set of observations unchanged.
#ifndef XRL_CORE_STUDENTS_OBLIQUE_ROUNDING_H_
#define XRL_CORE_STUDENTS_OBLIQUE_ROUNDING_H_

#include <span>
#include <vector>

#include "core/rl/action_space.h"
#include "core/students/tree.h"

namespace xrl::students {

// `v` rounded to `digits` (1..17) significant decimal digits (0, inf and NaN unchanged).
double RoundSignificant(double v, int digits);

template <rl::ActionSpace Space>
struct RoundedTree {
  Tree<Space> tree;
  // Per node, the significant digits its split was rounded to (0 for a leaf or an
  // axis-aligned split, which are left as they are).
  std::vector<int> digits;
  // Rows of the observations that reach a different leaf in `tree` than in the input tree.
  int changed_rows = 0;
};

// Every oblique split of `tree` rounded, node by node, to the fewest significant digits d in
// 1..17 for which every row of `obs` that reaches the node is routed to the same child as before
// (weights and threshold rounded to d digits each; a weight that rounds below 10^(1-d) of the
// largest becomes 0 and is dropped, and a split left with one feature of weight 1 becomes
// axis-aligned). 17 digits reproduce a double, so a d always exists and changed_rows is 0 on
// `obs` (it is counted, not assumed). `obs`: row-major, tree.obs_dim() floats per row.
template <rl::ActionSpace Space>
RoundedTree<Space> RoundObliqueSplits(const Tree<Space>& tree, std::span<const float> obs);

// Rows of `obs` (row-major, obs_dim floats per row) whose leaf differs between `a` and `b`.
template <rl::ActionSpace Space>
int CountChangedLeaves(const Tree<Space>& a, const Tree<Space>& b, std::span<const float> obs);

extern template RoundedTree<rl::Discrete> RoundObliqueSplits(const Tree<rl::Discrete>&,
                                                             std::span<const float>);
extern template RoundedTree<rl::Box> RoundObliqueSplits(const Tree<rl::Box>&,
                                                        std::span<const float>);
extern template int CountChangedLeaves(const Tree<rl::Discrete>&, const Tree<rl::Discrete>&,
                                       std::span<const float>);
extern template int CountChangedLeaves(const Tree<rl::Box>&, const Tree<rl::Box>&,
                                       std::span<const float>);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_OBLIQUE_ROUNDING_H_
