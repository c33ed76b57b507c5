#include "core/explain/counterfactual.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/explain/regions.h"

namespace xrl::explain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr float kMaxFloat = std::numeric_limits<float>::max();
// Float32 steps tried when nudging a closed-form point across a linear boundary.
constexpr int kMaxNudges = 64;

// Validates obs and feature_std (the rules in the header) and returns the scale to use.
absl::StatusOr<std::vector<double>> CheckInputs(const envs::EnvSpec& spec, int obs_dim,
                                                std::span<const float> obs,
                                                std::span<const double> feature_std) {
  if (static_cast<int>(obs.size()) != obs_dim) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation has ", obs.size(), " values; ", spec.id, " needs ", obs_dim));
  }
  for (int j = 0; j < obs_dim; ++j) {
    if (!std::isfinite(obs[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", j, "] (", spec.observation_names[j], ") is not finite"));
    }
  }
  std::vector<double> scale(obs_dim, 1.0);
  if (feature_std.empty()) return scale;
  if (static_cast<int>(feature_std.size()) != obs_dim) {
    return absl::InvalidArgumentError(absl::StrCat("feature_std has ", feature_std.size(),
                                                   " values; ", spec.id, " needs ", obs_dim));
  }
  for (int j = 0; j < obs_dim; ++j) {
    const double s = feature_std[j];
    if (!std::isfinite(s) || s < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("feature_std[", j, "] (",
                                                     spec.observation_names[j], ") = ", s,
                                                     " must be finite and >= 0"));
    }
    if (s > 0.0) scale[j] = s;
  }
  return scale;
}

Counterfactual Change(const envs::EnvSpec& spec, int j, float from, float to, double scale,
                      int action) {
  Counterfactual c;
  c.feature = j;
  c.name = spec.observation_names[j];
  c.value = to;
  c.change = static_cast<double>(to) - static_cast<double>(from);
  c.scaled_change = std::abs(c.change) / scale;
  c.action = action;
  c.action_name = spec.action_names[action];
  return c;
}

// Whether `a` is the better change of one feature: smaller, then the decrease.
bool SmallerChange(const Counterfactual& a, const Counterfactual& b) {
  if (std::abs(a.change) != std::abs(b.change)) return std::abs(a.change) < std::abs(b.change);
  return a.change < b.change;
}

void SortPerFeature(std::vector<Counterfactual>* v) {
  std::sort(v->begin(), v->end(), [](const Counterfactual& a, const Counterfactual& b) {
    if (a.scaled_change != b.scaled_change) return a.scaled_change < b.scaled_change;
    return a.feature < b.feature;
  });
}

Counterfactuals Start(const envs::EnvSpec& spec, int action, std::vector<double> scale) {
  Counterfactuals out;
  out.action = action;
  out.action_name = spec.action_names[action];
  out.feature_std = std::move(scale);
  return out;
}

NearestCounterfactual Nearest(const envs::EnvSpec& spec, std::span<const float> obs,
                              std::vector<float> point, int action,
                              const std::vector<double>& scale) {
  NearestCounterfactual n;
  n.action = action;
  n.action_name = spec.action_names[action];
  for (size_t j = 0; j < obs.size(); ++j) {
    if (point[j] == obs[j]) continue;
    n.changes.push_back(Change(spec, static_cast<int>(j), obs[j], point[j], scale[j], action));
    n.distance = std::max(n.distance, n.changes.back().scaled_change);
  }
  n.observation = std::move(point);
  return n;
}

// ---- Trees ----

// `obs` moved into `box` ∩ space feature by feature, each feature by its smallest change (0 when
// already inside); nullopt when the box holds no float32 value of a feature that must change.
std::optional<std::vector<float>> MoveInto(const Box& box, const envs::BoxSpace& space,
                                           std::span<const float> obs) {
  std::vector<float> point(obs.begin(), obs.end());
  for (size_t j = 0; j < point.size(); ++j) {
    const double x = obs[j];
    if (box.lower[j] < x && x <= box.upper[j]) continue;
    const std::optional<std::pair<float, float>> range =
        FloatRange(box.lower[j], box.upper[j], space.low[j], space.high[j]);
    if (!range.has_value()) return std::nullopt;
    point[j] = std::clamp(obs[j], range->first, range->second);
  }
  return point;
}

// ---- Logistic regression ----

// The model as an affine map of the raw features: logit[c] + slope(c, :) * (x' - obs).
struct LinearView {
  Eigen::VectorXd logits;  // at obs, per class index (classes())
  Eigen::MatrixXd slope;   // d logit[c] / d raw feature j
  int current = 0;         // argmax of logits, ties to the lowest index: the model's Act
};

LinearView View(const students::LogisticRegression& model, std::span<const float> obs) {
  const students::LogisticRegression::Contributions c = model.Explain(obs);
  const int k = static_cast<int>(c.classes.size());
  const int d = model.obs_dim();
  LinearView v;
  v.logits = Eigen::Map<const Eigen::VectorXd>(c.logits.data(), k);
  v.slope = Eigen::MatrixXd::Zero(k, d);
  // Two classes: one row, the logit of the higher class; the lower class's logit is 0.
  for (int row = 0; row < model.coef().rows(); ++row) {
    const int cls = k == 2 ? 1 : row;
    for (int j = 0; j < d; ++j) {
      const double unit = model.standardized() ? model.feature_scale()[j] : 1.0;
      v.slope(cls, j) = model.coef()(row, j) / unit;
    }
  }
  for (int cls = 1; cls < k; ++cls) {
    if (v.logits[cls] > v.logits[v.current]) v.current = cls;
  }
  return v;
}

// The finite limit of feature j's new values in direction s (+1 up, -1 down).
float Limit(const envs::BoxSpace& space, int j, int s) {
  return s > 0 ? std::min(space.high[j], kMaxFloat) : std::max(space.low[j], -kMaxFloat);
}

bool InSpace(const envs::BoxSpace& space, int j, float v) {
  return space.low[j] <= v && v <= space.high[j];
}

// The float32 value of feature j beyond obs[j] in direction s, nearest obs[j], at which Act
// differs from `action`, searched from the estimate obs[j] + s * reach; nullopt if none in the
// space. Invariant: along one feature the current class wins on an interval (an intersection of
// half-lines), so once Act has switched it stays switched further out.
std::optional<float> FirstSwitch(const students::LogisticRegression& model,
                                 std::span<const float> obs, int j, int s, double reach, int action,
                                 const envs::BoxSpace& space) {
  const float x = obs[j];
  const float away = s > 0 ? kInfF : -kInfF;
  const double far = Limit(space, j, s);
  const double near = Limit(space, j, -s);
  double target = x + s * reach;
  target = s > 0 ? std::clamp(target, near, far) : std::clamp(target, far, near);
  float v = static_cast<float>(target);  // within [-FLT_MAX, FLT_MAX]
  if (v == x) v = std::nextafter(x, away);
  if (s > 0 ? !(v > x) : !(v < x)) return std::nullopt;  // obs[j] is beyond its bound
  if (!InSpace(space, j, v)) return std::nullopt;
  std::vector<float> probe(obs.begin(), obs.end());
  const auto switches = [&](float value) {
    probe[j] = value;
    return model.Act(probe) != action;
  };
  if (switches(v)) {
    for (int i = 0; i < kMaxNudges; ++i) {
      const float w = std::nextafter(v, -away);
      if (w == x || !InSpace(space, j, w) || !switches(w)) break;
      v = w;
    }
    return v;
  }
  for (int i = 0; i < kMaxNudges; ++i) {
    v = std::nextafter(v, away);
    if (!InSpace(space, j, v) || !std::isfinite(v)) return std::nullopt;
    if (switches(v)) return v;
  }
  return std::nullopt;
}

// The smallest r >= 0 with sum_i weight_i * min(r, cap_i) >= margin (weight_i > 0, cap_i >= 0):
// the scaled L-infinity radius that closes a linear margin when feature i can move at most cap_i
// scaled units. nullopt when the caps stop it short.
std::optional<double> Radius(std::vector<std::pair<double, double>> cap_weight, double margin) {
  std::sort(cap_weight.begin(), cap_weight.end());
  std::vector<double> slope(cap_weight.size() + 1, 0.0);  // slope[i]: weight of items i..
  for (size_t i = cap_weight.size(); i-- > 0;) slope[i] = slope[i + 1] + cap_weight[i].second;
  double used = 0.0;
  double r = 0.0;
  for (size_t i = 0; i < cap_weight.size(); ++i) {
    const double cap = cap_weight[i].first;
    if (used + slope[i] * (cap - r) >= margin) return r + (margin - used) / slope[i];
    used += slope[i] * (cap - r);
    r = cap;
  }
  return std::nullopt;
}

// The nearest point (scaled L-inf) where class `other` overtakes the current class, moved across
// by float32 steps until Act switches; nullopt if the space's bounds or the nudges do not get it
// there.
std::optional<std::vector<float>> LinearCrossing(const students::LogisticRegression& model,
                                                 const LinearView& view, int other,
                                                 std::span<const float> obs,
                                                 const envs::BoxSpace& space,
                                                 const std::vector<double>& scale) {
  const int d = model.obs_dim();
  const double margin = view.logits[view.current] - view.logits[other];
  std::vector<int> dir(d, 0);  // +1 / -1: the way feature j raises `other` against current
  std::vector<double> room(d, 0.0);
  std::vector<std::pair<double, double>> cap_weight;
  for (int j = 0; j < d; ++j) {
    const double h = view.slope(other, j) - view.slope(view.current, j);
    // A feature outside the space stays where it is (see the header's rules).
    if (h == 0.0 || !InSpace(space, j, obs[j])) continue;
    dir[j] = h > 0 ? 1 : -1;
    room[j] = std::abs(static_cast<double>(Limit(space, j, dir[j])) - obs[j]);
    cap_weight.emplace_back(room[j] / scale[j], std::abs(h) * scale[j]);
  }
  const std::optional<double> r = Radius(cap_weight, margin);
  if (!r.has_value()) return std::nullopt;
  std::vector<float> point(obs.begin(), obs.end());
  for (int j = 0; j < d; ++j) {
    if (dir[j] == 0) continue;
    const double target = obs[j] + dir[j] * std::min(*r * scale[j], room[j]);
    const float limit = Limit(space, j, dir[j]);
    // Rounded away from obs[j], so that each feature moves at least its real-valued amount.
    float v = static_cast<float>(target);
    if (dir[j] > 0 && v < target) v = std::min(std::nextafter(v, kInfF), limit);
    if (dir[j] < 0 && v > target) v = std::max(std::nextafter(v, -kInfF), limit);
    point[j] = v;
  }
  const int action = model.classes()[view.current];
  for (int i = 0; model.Act(point) == action; ++i) {
    if (i == kMaxNudges) return std::nullopt;
    bool moved = false;
    for (int j = 0; j < d; ++j) {
      if (dir[j] == 0 || point[j] == Limit(space, j, dir[j])) continue;
      point[j] = std::nextafter(point[j], dir[j] > 0 ? kInfF : -kInfF);
      moved = true;
    }
    if (!moved) return std::nullopt;
  }
  return point;
}

}  // namespace

absl::StatusOr<Counterfactuals> TreeCounterfactuals(const students::DecisionTree& tree,
                                                    std::span<const float> obs,
                                                    std::span<const double> feature_std) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(tree.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  absl::StatusOr<std::vector<double>> scale = CheckInputs(spec, tree.obs_dim(), obs, feature_std);
  if (!scale.ok()) return scale.status();
  Counterfactuals out = Start(spec, tree.Act(obs), *std::move(scale));
  const std::vector<double>& unit = out.feature_std;

  // Per feature the best single-feature move (new value, action); overall the best point. Names
  // and Counterfactual structs are built for the winners only.
  const int d = tree.obs_dim();
  std::vector<std::optional<std::pair<float, int>>> best(d);
  std::optional<std::pair<std::vector<float>, int>> nearest;
  double best_distance = kInf;
  double best_sum = kInf;
  for (const LeafBox& leaf : LeafBoxes(tree)) {
    const int action = tree.nodes()[leaf.node].action;
    if (action == out.action) continue;
    std::optional<std::vector<float>> point = MoveInto(leaf.box, spec.observation_space, obs);
    if (!point.has_value()) continue;
    int changed = 0;
    int last = 0;
    double distance = 0.0;
    double sum = 0.0;
    for (int j = 0; j < d; ++j) {
      if ((*point)[j] == obs[j]) continue;
      const double scaled = std::abs(static_cast<double>((*point)[j]) - obs[j]) / unit[j];
      ++changed;
      last = j;
      distance = std::max(distance, scaled);
      sum += scaled;
    }
    // Invariant: obs's own leaf has out.action, so every other leaf needs some change.
    assert(changed > 0);
    if (changed == 1) {
      const float v = (*point)[last];
      std::optional<std::pair<float, int>>& b = best[last];
      const double delta = std::abs(static_cast<double>(v) - obs[last]);
      const double best_delta = b ? std::abs(static_cast<double>(b->first) - obs[last]) : kInf;
      // Smaller, then the decrease.
      if (delta < best_delta || (delta == best_delta && v < b->first)) b.emplace(v, action);
    }
    // Leaves come in ascending node order, so strict comparisons keep the lower node on ties.
    if (distance < best_distance || (distance == best_distance && sum < best_sum)) {
      best_distance = distance;
      best_sum = sum;
      nearest.emplace(*std::move(point), action);
    }
  }
  for (int j = 0; j < d; ++j) {
    if (best[j])
      out.per_feature.push_back(Change(spec, j, obs[j], best[j]->first, unit[j], best[j]->second));
  }
  SortPerFeature(&out.per_feature);
  if (nearest) out.nearest = Nearest(spec, obs, std::move(nearest->first), nearest->second, unit);
  return out;
}

absl::StatusOr<Counterfactuals> LinearCounterfactuals(const students::LogisticRegression& model,
                                                      std::span<const float> obs,
                                                      std::span<const double> feature_std) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(model.env_id());
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  absl::StatusOr<std::vector<double>> scale = CheckInputs(spec, model.obs_dim(), obs, feature_std);
  if (!scale.ok()) return scale.status();
  const int action = model.Act(obs);
  Counterfactuals out = Start(spec, action, *std::move(scale));
  const std::vector<double>& unit = out.feature_std;
  const int k = static_cast<int>(model.classes().size());
  if (k < 2) return out;  // one class: nothing else is ever chosen
  const LinearView view = View(model, obs);
  assert(model.classes()[view.current] == action);
  const envs::BoxSpace& space = spec.observation_space;
  std::vector<float> probe(obs.begin(), obs.end());

  for (int j = 0; j < model.obs_dim(); ++j) {
    std::optional<Counterfactual> best;
    for (const int s : {-1, 1}) {
      double reach = kInf;  // distance along s to the first class that catches up
      for (int other = 0; other < k; ++other) {
        if (other == view.current) continue;
        const double h = s * (view.slope(other, j) - view.slope(view.current, j));
        if (h > 0.0) reach = std::min(reach, (view.logits[view.current] - view.logits[other]) / h);
      }
      if (reach == kInf) continue;
      const std::optional<float> v = FirstSwitch(model, obs, j, s, reach, action, space);
      if (!v.has_value()) continue;
      probe[j] = *v;
      const Counterfactual c = Change(spec, j, obs[j], *v, unit[j], model.Act(probe));
      probe[j] = obs[j];
      if (!best.has_value() || SmallerChange(c, *best)) best = c;
    }
    if (best.has_value()) out.per_feature.push_back(*std::move(best));
  }
  SortPerFeature(&out.per_feature);

  for (int other = 0; other < k; ++other) {
    if (other == view.current) continue;
    std::optional<std::vector<float>> point = LinearCrossing(model, view, other, obs, space, unit);
    if (!point.has_value()) continue;
    const int switched = model.Act(*point);
    NearestCounterfactual n = Nearest(spec, obs, *std::move(point), switched, unit);
    if (!out.nearest.has_value() || n.distance < out.nearest->distance) out.nearest = std::move(n);
  }
  return out;
}

absl::StatusOr<Counterfactuals> FindCounterfactuals(const rl::Policy& policy,
                                                    std::span<const float> obs,
                                                    std::span<const double> feature_std) {
  if (const auto* tree = dynamic_cast<const students::DecisionTree*>(&policy)) {
    if (tree->has_oblique_splits()) {
      return absl::FailedPreconditionError(
          "counterfactuals are not built for oblique trees yet (axis-aligned trees only)");
    }
    return TreeCounterfactuals(*tree, obs, feature_std);
  }
  if (const auto* logreg = dynamic_cast<const students::LogisticRegression*>(&policy)) {
    return LinearCounterfactuals(*logreg, obs, feature_std);
  }
  return absl::UnimplementedError(
      "counterfactuals need a decision tree or a logistic regression student");
}

}  // namespace xrl::explain
