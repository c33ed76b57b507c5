#include "core/students/oblique_rounding.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <utility>

namespace xrl::students {
namespace {

// Split `n` with its weights and threshold rounded to `digits`; weights below 10^(1-digits) of
// the largest (which is 1 after fitting) dropped; one feature of weight 1 left: axis-aligned.
TreeNode Rounded(const TreeNode& n, int digits) {
  TreeNode out = n;
  out.split_features.clear();
  out.split_weights.clear();
  double largest = 0.0;
  for (double w : n.split_weights) largest = std::max(largest, std::abs(w));
  const double floor = largest * std::pow(10.0, 1 - digits);
  for (size_t i = 0; i < n.split_weights.size(); ++i) {
    const double w = RoundSignificant(n.split_weights[i], digits);
    if (!(std::abs(w) >= floor) || w == 0.0) continue;
    out.split_features.push_back(n.split_features[i]);
    out.split_weights.push_back(w);
  }
  out.threshold = RoundSignificant(n.threshold, digits);
  if (out.split_features.empty()) return n;  // cannot happen for a fitted split: keep it
  out.feature = out.split_features[0];
  if (out.split_features.size() == 1 && out.split_weights[0] == 1.0) {
    out.split_features.clear();
    out.split_weights.clear();
  }
  return out;
}

}  // namespace

double RoundSignificant(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  // Through the decimal representation, so that the value is the nearest double to the printed
  // one (what a reader of the rule would type).
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  return std::strtod(buf, nullptr);
}

template <rl::ActionSpace Space>
RoundedTree<Space> RoundObliqueSplits(const Tree<Space>& tree, std::span<const float> obs) {
  const int d = tree.obs_dim();
  const int rows = d > 0 ? static_cast<int>(obs.size()) / d : 0;
  std::vector<TreeNode> nodes = tree.nodes();
  // Per node, the rows that reach it in the input tree.
  std::vector<std::vector<int>> reach(nodes.size());
  for (int r = 0; r < rows; ++r) {
    for (int i : tree.Path(obs.subspan(static_cast<size_t>(r) * d, d))) reach[i].push_back(r);
  }
  std::vector<int> digits(nodes.size(), 0);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const TreeNode& n = tree.nodes()[i];
    if (!n.is_oblique()) continue;
    // Invariant: changing only node i's test, a row's leaf changes iff its route at i does, so
    // nodes are rounded independently.
    for (int dg = 1; dg <= 17; ++dg) {
      const TreeNode candidate = Rounded(n, dg);
      bool same = true;
      for (int r : reach[i]) {
        const std::span<const float> x = obs.subspan(static_cast<size_t>(r) * d, d);
        if (GoesLeft(candidate, x) != GoesLeft(n, x)) {
          same = false;
          break;
        }
      }
      if (same || dg == 17) {
        nodes[i] = candidate;
        digits[i] = dg;
        break;
      }
    }
  }
  std::optional<Tree<Space>> out;
  if constexpr (Space::kContinuous) {
    out.emplace(tree.env_id(), d, tree.action_low(), tree.action_high(), std::move(nodes));
  } else {
    out.emplace(tree.env_id(), d, tree.num_outputs(), std::move(nodes), tree.criterion());
  }
  const int changed = CountChangedLeaves(tree, *out, obs);
  return {.tree = *std::move(out), .digits = std::move(digits), .changed_rows = changed};
}

template <rl::ActionSpace Space>
int CountChangedLeaves(const Tree<Space>& a, const Tree<Space>& b, std::span<const float> obs) {
  const int d = a.obs_dim();
  const int rows = d > 0 ? static_cast<int>(obs.size()) / d : 0;
  int changed = 0;
  for (int r = 0; r < rows; ++r) {
    const std::span<const float> x = obs.subspan(static_cast<size_t>(r) * d, d);
    changed += a.Leaf(x) != b.Leaf(x);
  }
  return changed;
}

template RoundedTree<rl::Discrete> RoundObliqueSplits(const Tree<rl::Discrete>&,
                                                      std::span<const float>);
template RoundedTree<rl::Box> RoundObliqueSplits(const Tree<rl::Box>&, std::span<const float>);
template int CountChangedLeaves(const Tree<rl::Discrete>&, const Tree<rl::Discrete>&,
                                std::span<const float>);
template int CountChangedLeaves(const Tree<rl::Box>&, const Tree<rl::Box>&, std::span<const float>);

}  // namespace xrl::students
