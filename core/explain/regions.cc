#include "core/explain/regions.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/envs/registry.h"

namespace xrl::explain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kMaxFloat = std::numeric_limits<float>::max();
constexpr size_t kMaxQueryLength = 4096;

// The smallest finite float32 strictly greater than t.
std::optional<float> FloatAbove(double t) {
  if (std::isnan(t) || t >= kMaxFloat) return std::nullopt;
  if (t < -kMaxFloat) return static_cast<float>(-kMaxFloat);
  // |t| <= FLT_MAX here, so the conversion rounds to nearest without overflow.
  float f = static_cast<float>(t);
  if (static_cast<double>(f) <= t) f = std::nextafter(f, kInfF);
  return f;
}

// The largest finite float32 less than or equal to t.
std::optional<float> FloatAtMost(double t) {
  if (std::isnan(t) || t < -kMaxFloat) return std::nullopt;
  if (t >= kMaxFloat) return static_cast<float>(kMaxFloat);
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -kInfF);
  return f;
}

// The largest finite float32 strictly less than t, -inf when there is none: for float32 x,
// x < t exactly when x <= FloatBelow(t), and x >= t exactly when x > FloatBelow(t).
double FloatBelow(double t) {
  if (t > kMaxFloat) return kMaxFloat;
  const std::optional<float> f = FloatAtMost(t);
  if (!f.has_value()) return -kInf;
  if (static_cast<double>(*f) < t) return *f;
  return std::nextafter(*f, -kInfF);  // -inf when *f is the lowest float32
}

std::string KnownNames(const envs::EnvSpec& spec) {
  return absl::StrCat(spec.id, " features: ", absl::StrJoin(spec.observation_names, ", "));
}

absl::Status Malformed(size_t index, absl::string_view term, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("region query term ", index, " ('", term, "') is malformed: ", why,
                   "; expected NAME OP NUMBER with OP one of <, <=, >, >=, ="));
}

// Narrows `box` by one term (1-based `index`, for messages).
absl::Status ApplyTerm(const envs::EnvSpec& spec, size_t index, absl::string_view raw, Box* box) {
  const absl::string_view term = absl::StripAsciiWhitespace(raw);
  const size_t op_pos = term.find_first_of("<>=");
  if (op_pos == absl::string_view::npos) return Malformed(index, term, "no operator");
  const absl::string_view name = absl::StripAsciiWhitespace(term.substr(0, op_pos));
  if (name.empty()) return Malformed(index, term, "no feature name");
  absl::string_view rest = term.substr(op_pos);
  absl::string_view op = rest.substr(0, 1);
  if (absl::StartsWith(rest, "<=") || absl::StartsWith(rest, ">=")) op = rest.substr(0, 2);
  const absl::string_view number = absl::StripAsciiWhitespace(rest.substr(op.size()));
  if (number.empty()) return Malformed(index, term, "no number");
  if (number.find_first_of("<>=") != absl::string_view::npos) {
    return Malformed(index, term, "unknown operator");
  }
  double t = 0.0;
  if (!absl::SimpleAtod(number, &t)) {
    return Malformed(index, term, absl::StrCat("'", number, "' is not a number"));
  }
  if (std::isnan(t)) {
    return absl::InvalidArgumentError(
        absl::StrCat("region query term ", index, " ('", term, "'): the number is NaN"));
  }
  const auto it = std::find(spec.observation_names.begin(), spec.observation_names.end(), name);
  if (it == spec.observation_names.end()) {
    return absl::InvalidArgumentError(absl::StrCat("region query term ", index, " ('", term,
                                                   "'): unknown feature '", name, "'; ",
                                                   KnownNames(spec)));
  }
  const size_t j = static_cast<size_t>(it - spec.observation_names.begin());
  double& lower = box->lower[j];
  double& upper = box->upper[j];
  if (op == "<=") {
    upper = std::min(upper, t);
  } else if (op == "<") {
    upper = std::min(upper, FloatBelow(t));
  } else if (op == ">") {
    lower = std::max(lower, t);
  } else if (op == ">=") {
    lower = std::max(lower, FloatBelow(t));
  } else {  // "="
    if (!(std::abs(t) <= kMaxFloat)) {
      return absl::InvalidArgumentError(absl::StrCat("region query term ", index, " ('", term,
                                                     "'): no finite float32 equals ", number));
    }
    const float f = static_cast<float>(t);
    lower = std::max(lower, static_cast<double>(std::nextafter(f, -kInfF)));
    upper = std::min(upper, static_cast<double>(f));
  }
  return absl::OkStatus();
}

// Every feature of the parsed box must hold a float32 value of the observation space.
absl::Status CheckNotEmpty(const envs::EnvSpec& spec, const Box& box) {
  for (int j = 0; j < box.dim(); ++j) {
    const std::string& name = spec.observation_names[j];
    if (box.lower[j] >= box.upper[j]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "empty region: no value of %s is > %.9g and <= %.9g", name, box.lower[j], box.upper[j]));
    }
    const float low = spec.observation_space.low[j];
    const float high = spec.observation_space.high[j];
    if (!FloatRange(box.lower[j], box.upper[j], low, high).has_value()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "empty region: no float32 value of %s in (%.9g, %.9g] lies in the observation space "
          "[%.9g, %.9g]",
          name, box.lower[j], box.upper[j], low, high));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckBox(const students::DecisionTree& tree, const Box& box) {
  // A leaf of an oblique tree is an intersection of half-spaces, not a box.
  if (tree.has_oblique_splits()) {
    return absl::FailedPreconditionError(
        "regions are not built for oblique trees yet (axis-aligned trees only)");
  }
  if (box.dim() != tree.obs_dim() || box.upper.size() != box.lower.size()) {
    return absl::InvalidArgumentError(absl::StrCat("box has ", box.lower.size(), " lower and ",
                                                   box.upper.size(), " upper bounds; ",
                                                   tree.env_id(), " needs ", tree.obs_dim()));
  }
  for (int j = 0; j < box.dim(); ++j) {
    if (std::isnan(box.lower[j]) || std::isnan(box.upper[j])) {
      return absl::InvalidArgumentError(absl::StrCat("box bound of feature ", j, " is NaN"));
    }
  }
  return absl::OkStatus();
}

// The point of a ∩ b ∩ space nearest 0 in every feature, if that intersection holds one.
std::optional<std::vector<float>> PointIn(const Box& a, const Box& b, const envs::BoxSpace& space) {
  std::vector<float> point(a.lower.size());
  for (size_t j = 0; j < point.size(); ++j) {
    const std::optional<std::pair<float, float>> range =
        FloatRange(std::max(a.lower[j], b.lower[j]), std::min(a.upper[j], b.upper[j]), space.low[j],
                   space.high[j]);
    if (!range.has_value()) return std::nullopt;
    point[j] = std::clamp(0.0f, range->first, range->second);
  }
  return point;
}

}  // namespace

Box Box::Unbounded(int dim) {
  return {std::vector<double>(dim, -kInf), std::vector<double>(dim, kInf)};
}

bool Box::Contains(std::span<const float> x) const {
  if (x.size() != lower.size()) return false;
  for (size_t j = 0; j < x.size(); ++j) {
    const double v = x[j];
    if (!(lower[j] < v && v <= upper[j])) return false;
  }
  return true;
}

std::optional<std::pair<float, float>> FloatRange(double lower, double upper, float low,
                                                  float high) {
  const std::optional<float> above = FloatAbove(lower);
  const std::optional<float> at_most = FloatAtMost(upper);
  if (!above.has_value() || !at_most.has_value()) return std::nullopt;
  const float first = std::max(*above, low);
  const float last = std::min(*at_most, high);
  if (!(first <= last)) return std::nullopt;
  return std::make_pair(first, last);
}

std::vector<LeafBox> LeafBoxes(const students::DecisionTree& tree) {
  const std::vector<students::TreeNode>& nodes = tree.nodes();
  // Invariant (DecisionTree's): a child's index exceeds its parent's, so boxes[i] is complete
  // before node i is visited.
  std::vector<Box> boxes(nodes.size(), Box::Unbounded(tree.obs_dim()));
  std::vector<LeafBox> leaves;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const students::TreeNode& n = nodes[i];
    assert(!std::isnan(n.threshold));
    if (n.is_leaf()) {
      leaves.push_back({static_cast<int>(i), boxes[i]});
      continue;
    }
    Box left = boxes[i];
    left.upper[n.feature] = std::min(left.upper[n.feature], n.threshold);
    Box right = boxes[i];
    right.lower[n.feature] = std::max(right.lower[n.feature], n.threshold);
    boxes[n.left] = std::move(left);
    boxes[n.right] = std::move(right);
  }
  return leaves;
}

absl::StatusOr<Box> ParseRegionQuery(std::string_view env_id, std::string_view query) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(env_id);
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  if (query.size() > kMaxQueryLength) {
    return absl::InvalidArgumentError(
        absl::StrCat("region query has ", query.size(), " characters; at most ", kMaxQueryLength));
  }
  Box box = Box::Unbounded(spec.obs_dim());
  const absl::string_view trimmed =
      absl::StripAsciiWhitespace(absl::string_view(query.data(), query.size()));
  if (trimmed.empty()) return box;
  const std::vector<absl::string_view> terms = absl::StrSplit(trimmed, ',');
  for (size_t k = 0; k < terms.size(); ++k) {
    absl::Status s = ApplyTerm(spec, k + 1, terms[k], &box);
    if (!s.ok()) return s;
  }
  absl::Status s = CheckNotEmpty(spec, box);
  if (!s.ok()) return s;
  return box;
}

absl::StatusOr<std::vector<Region>> QueryRegions(const students::DecisionTree& tree,
                                                 const Box& query, const data::Dataset* dataset) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(tree.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  if (absl::Status s = CheckBox(tree, query); !s.ok()) return s;
  // Rows per leaf node, and of those the rows inside the query.
  std::vector<int> in_leaf(tree.nodes().size(), 0);
  std::vector<int> in_both(tree.nodes().size(), 0);
  if (dataset != nullptr) {
    if (dataset->env_id != tree.env_id() || dataset->obs_dim != tree.obs_dim()) {
      return absl::InvalidArgumentError(absl::StrCat("dataset is of ", dataset->env_id, " with ",
                                                     dataset->obs_dim, " features; the tree is of ",
                                                     tree.env_id(), " with ", tree.obs_dim()));
    }
    if (absl::Status s = dataset->Validate(); !s.ok()) return s;
    for (int i = 0; i < dataset->size(); ++i) {
      const int leaf = tree.Leaf(dataset->row(i));
      ++in_leaf[leaf];
      if (query.Contains(dataset->row(i))) ++in_both[leaf];
    }
  }
  std::vector<Region> regions;
  for (LeafBox& leaf : LeafBoxes(tree)) {
    if (!PointIn(leaf.box, query, spec.observation_space).has_value()) continue;
    Region r;
    r.leaf = leaf.node;
    r.box = std::move(leaf.box);
    r.action = tree.nodes()[leaf.node].action;
    r.action_name = spec.action_names[r.action];
    if (dataset != nullptr) {
      const double n = dataset->size();
      RegionStates states;
      states.in_leaf = in_leaf[leaf.node];
      states.in_leaf_and_query = in_both[leaf.node];
      states.share_in_leaf = n > 0 ? states.in_leaf / n : 0.0;
      states.share_in_leaf_and_query = n > 0 ? states.in_leaf_and_query / n : 0.0;
      r.states = states;
    }
    regions.push_back(std::move(r));
  }
  return regions;
}

absl::StatusOr<std::optional<std::vector<float>>> FindActionWitness(
    const students::DecisionTree& tree, const Box& box, int action) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(tree.env_id());
  if (!found.ok()) return found.status();
  if (absl::Status s = CheckBox(tree, box); !s.ok()) return s;
  if (action < 0 || action >= tree.num_actions()) {
    return absl::InvalidArgumentError(absl::StrCat("action ", action,
                                                   " is out of range: ", tree.env_id(),
                                                   " has actions 0..", tree.num_actions() - 1));
  }
  for (const LeafBox& leaf : LeafBoxes(tree)) {
    if (tree.nodes()[leaf.node].action != action) continue;
    std::optional<std::vector<float>> point = PointIn(leaf.box, box, (*found)->observation_space);
    if (point.has_value()) {
      assert(tree.Leaf(*point) == leaf.node);
      return point;
    }
  }
  return std::optional<std::vector<float>>();
}

absl::StatusOr<bool> ChoosesAction(const students::DecisionTree& tree, const Box& box, int action) {
  absl::StatusOr<std::optional<std::vector<float>>> witness = FindActionWitness(tree, box, action);
  if (!witness.ok()) return witness.status();
  return witness->has_value();
}

}  // namespace xrl::explain
