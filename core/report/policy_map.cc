#include "core/report/policy_map.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/tree.h"

namespace xrl::report {
namespace {

// How the map's two coordinates relate to the observation.
enum class View {
  kObservation,  // the observation is (x, y) itself (the MountainCars)
  kPendulum,     // x = the angle atan2(sin, cos), y = the angular velocity
};

absl::StatusOr<View> ViewOf(const std::string& env_id) {
  if (env_id == "MountainCar-v0" || env_id == "MountainCarContinuous-v0") {
    return View::kObservation;
  }
  if (env_id == "Pendulum-v1") return View::kPendulum;
  return absl::InvalidArgumentError(
      absl::StrCat(env_id,
                   " has no policy map (MountainCar-v0, MountainCarContinuous-v0 and "
                   "Pendulum-v1 have)"));
}

std::vector<float> ObsAt(View view, double x, double y) {
  if (view == View::kObservation) return {static_cast<float>(x), static_cast<float>(y)};
  return {static_cast<float>(std::cos(x)), static_cast<float>(std::sin(x)), static_cast<float>(y)};
}

std::pair<double, double> PointOf(View view, std::span<const float> obs) {
  if (view == View::kObservation) return {obs[0], obs[1]};
  return {std::atan2(static_cast<double>(obs[1]), static_cast<double>(obs[0])), obs[2]};
}

// The exact split segments of a tree over its own two features, each clipped to its node's box.
void BoxSplits(const std::vector<students::TreeNode>& nodes, int node, double x0, double x1,
               double y0, double y1, std::vector<Segment>& out) {
  const students::TreeNode& n = nodes[node];
  if (n.feature < 0) return;
  if (n.feature == 0) {
    const double t = n.threshold;
    if (t > x0 && t < x1) out.push_back({t, y0, t, y1});
    BoxSplits(nodes, n.left, x0, std::min(t, x1), y0, y1, out);
    BoxSplits(nodes, n.right, std::max(t, x0), x1, y0, y1, out);
  } else {
    const double t = n.threshold;
    if (t > y0 && t < y1) out.push_back({x0, t, x1, t});
    BoxSplits(nodes, n.left, x0, x1, y0, std::min(t, y1), out);
    BoxSplits(nodes, n.right, x0, x1, std::max(t, y0), y1, out);
  }
}

// The edges between grid cells whose centres reach different leaves, merged into straight runs.
std::vector<Segment> LeafBoundaries(const std::vector<int>& leaf, const PolicyMap& m) {
  const double dx = (m.x_high - m.x_low) / m.nx;
  const double dy = (m.y_high - m.y_low) / m.ny;
  std::vector<Segment> out;
  // Vertical edges x = x_low + (ix + 1) dx between columns ix and ix + 1.
  for (int ix = 0; ix + 1 < m.nx; ++ix) {
    const double x = m.x_low + (ix + 1) * dx;
    int start = -1;
    for (int iy = 0; iy <= m.ny; ++iy) {
      const bool edge = iy < m.ny && leaf[iy * m.nx + ix] != leaf[iy * m.nx + ix + 1];
      if (edge && start < 0) start = iy;
      if (!edge && start >= 0) {
        out.push_back({x, m.y_low + start * dy, x, m.y_low + iy * dy});
        start = -1;
      }
    }
  }
  // Horizontal edges between rows iy and iy + 1.
  for (int iy = 0; iy + 1 < m.ny; ++iy) {
    const double y = m.y_low + (iy + 1) * dy;
    int start = -1;
    for (int ix = 0; ix <= m.nx; ++ix) {
      const bool edge = ix < m.nx && leaf[iy * m.nx + ix] != leaf[(iy + 1) * m.nx + ix];
      if (edge && start < 0) start = ix;
      if (!edge && start >= 0) {
        out.push_back({m.x_low + start * dx, y, m.x_low + ix * dx, y});
        start = -1;
      }
    }
  }
  return out;
}

// `episodes` greedy episodes of `act` from the evaluation seeds, as polylines in map coordinates.
absl::StatusOr<std::vector<std::vector<std::pair<double, double>>>> Trajectories(
    const std::string& env_id, View view, const MapAgent& agent, const PolicyMapOptions& options) {
  std::vector<std::vector<std::pair<double, double>>> out;
  for (int i = 0; i < options.trajectories; ++i) {
    absl::StatusOr<std::unique_ptr<envs::Env>> env = envs::MakeEnv(env_id);
    if (!env.ok()) return env.status();
    std::vector<float> obs((*env)->obs_dim());
    (*env)->Reset(options.seed + static_cast<uint64_t>(i), obs);
    out.emplace_back();
    out.back().push_back(PointOf(view, obs));
    while (true) {
      const double a = agent.act(obs);
      envs::StepResult r;
      if ((*env)->continuous_actions()) {
        const float action[1] = {static_cast<float>(a)};
        r = (*env)->Step(action, obs);
      } else {
        r = (*env)->Step(static_cast<int>(a), obs);
      }
      const std::pair<double, double> p = PointOf(view, obs);
      // The angle wraps from +pi to -pi: start a new polyline rather than draw across the map.
      if (view == View::kPendulum &&
          std::abs(p.first - out.back().back().first) > std::numbers::pi) {
        out.emplace_back();
      }
      out.back().push_back(p);
      if (r.terminated || r.truncated) break;
    }
  }
  return out;
}

}  // namespace

bool HasPolicyMap(const std::string& env_id) { return ViewOf(env_id).ok(); }

absl::StatusOr<PolicyMap> ComputePolicyMap(const std::string& env_id,
                                           const std::vector<MapAgent>& agents,
                                           const PolicyMapOptions& options) {
  absl::StatusOr<View> view = ViewOf(env_id);
  if (!view.ok()) return view.status();
  if (options.nx < 2 || options.nx > 1000 || options.ny < 2 || options.ny > 1000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "policy map grid: nx and ny must be 2..1000, got ", options.nx, " x ", options.ny));
  }
  if (options.trajectories < 0 || options.trajectories > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy map trajectories: must be 0..100, got ", options.trajectories));
  }
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(env_id);
  if (!found.ok()) return found.status();
  const envs::EnvSpec& spec = **found;
  PolicyMap m;
  m.env_id = env_id;
  m.nx = options.nx;
  m.ny = options.ny;
  m.episodes = options.trajectories;
  m.seed = options.seed;
  if (*view == View::kObservation) {
    m.x_name = spec.observation_names[0];
    m.y_name = spec.observation_names[1];
    m.x_low = spec.observation_space.low[0];
    m.x_high = spec.observation_space.high[0];
    m.y_low = spec.observation_space.low[1];
    m.y_high = spec.observation_space.high[1];
  } else {
    m.x_name = "Angle theta (rad, 0 = upright)";
    m.y_name = absl::StrCat(spec.observation_names[2], " (rad/s)");
    m.x_low = -std::numbers::pi;
    m.x_high = std::numbers::pi;
    m.y_low = spec.observation_space.low[2];
    m.y_high = spec.observation_space.high[2];
  }
  if (spec.continuous_actions()) {
    m.action_name = spec.action_names[0];
    m.action_low = spec.action_box.low[0];
    m.action_high = spec.action_box.high[0];
  } else {
    m.action_names = spec.action_names;
    m.action_low = 0;
    m.action_high = spec.num_actions() - 1;
  }
  const double dx = (m.x_high - m.x_low) / m.nx;
  const double dy = (m.y_high - m.y_low) / m.ny;
  for (const MapAgent& agent : agents) {
    if (!agent.act) {
      return absl::InvalidArgumentError(absl::StrCat("policy map agent ", agent.name, ": no act"));
    }
    if (agent.tree != nullptr) {
      for (const students::TreeNode& n : *agent.tree) {
        if (n.feature >= spec.obs_dim()) {
          return absl::InvalidArgumentError(absl::StrCat("policy map agent ", agent.name,
                                                         ": a split on feature ", n.feature, " of ",
                                                         spec.obs_dim()));
        }
      }
    }
    PolicyMapPanel panel;
    panel.name = agent.name;
    panel.label = agent.label;
    std::vector<int> leaf;
    for (int iy = 0; iy < m.ny; ++iy) {
      for (int ix = 0; ix < m.nx; ++ix) {
        const std::vector<float> obs =
            ObsAt(*view, m.x_low + (ix + 0.5) * dx, m.y_low + (iy + 0.5) * dy);
        panel.values.push_back(agent.act(obs));
        if (agent.tree != nullptr) leaf.push_back(students::LeafOf(*agent.tree, obs));
      }
    }
    if (agent.tree != nullptr && !agent.tree->empty()) {
      if (*view == View::kObservation) {
        BoxSplits(*agent.tree, 0, m.x_low, m.x_high, m.y_low, m.y_high, panel.splits);
      } else {
        panel.splits = LeafBoundaries(leaf, m);
      }
    }
    absl::StatusOr<std::vector<std::vector<std::pair<double, double>>>> t =
        Trajectories(env_id, *view, agent, options);
    if (!t.ok()) return t.status();
    panel.trajectories = *std::move(t);
    m.panels.push_back(std::move(panel));
  }
  return m;
}

}  // namespace xrl::report
