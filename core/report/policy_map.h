// Policy maps: the teacher's and each tree's action over a grid of a two-dimensional view of the
// state space, with the tree's split lines and a few evaluation trajectories of each agent. Drawn
// for MountainCar-v0 and MountainCarContinuous-v0 over their observation (position, velocity) and
// for Pendulum-v1 over (angle, angular velocity), the angle recovered from its (cos, sin)
// observation.
#ifndef XRL_CORE_REPORT_POLICY_MAP_H_
#define XRL_CORE_REPORT_POLICY_MAP_H_

#include <array>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/students/tree.h"

namespace xrl::report {

// An agent as the map sees it: its deterministic action for a raw observation (a discrete
// environment's action index, or the first action component clipped to the action box), and for
// a tree its nodes (the split lines come from them). `act` must be callable from one thread at a
// time; `tree` (may be null) must outlive ComputePolicyMap.
struct MapAgent {
  std::string name;   // AgentResult::name: "teacher", "tree-d2", ...
  std::string label;  // AgentResult::label
  std::function<double(std::span<const float>)> act;
  const std::vector<students::TreeNode>* tree = nullptr;
};

// A line segment (x0, y0) -> (x1, y1) in the map's coordinates.
using Segment = std::array<double, 4>;

struct PolicyMapPanel {
  std::string name;
  std::string label;
  // The agent's action at the centre of each grid cell, row-major from the lowest y:
  // values[iy * nx + ix].
  std::vector<double> values;
  // Where the tree's split tests change its leaf, in map coordinates; empty for a non-tree. For a
  // map over the observation itself (the two MountainCars) the exact split segments, each clipped
  // to its node's region; for Pendulum-v1, whose splits are on cos and sin of the angle, the
  // boundaries between cells that reach different leaves (exact to one cell; a test on the cosine
  // or sine is a pair of vertical lines there, and a node's region a union of angle intervals).
  std::vector<Segment> splits;
  // Each evaluation trajectory as polylines of (x, y); a trajectory is cut where it wraps round
  // (Pendulum-v1's angle passing +-pi).
  std::vector<std::vector<std::pair<double, double>>> trajectories;
};

struct PolicyMap {
  std::string env_id;
  std::string x_name, y_name;  // axis names with units where known
  double x_low = 0, x_high = 0, y_low = 0, y_high = 0;
  int nx = 0, ny = 0;
  // Discrete actions: their names (values are indices); empty for continuous actions, whose
  // values lie in [action_low, action_high] and are named action_name.
  std::vector<std::string> action_names;
  std::string action_name;
  double action_low = 0, action_high = 0;
  // Each panel's trajectories are its agent's episodes reset with seeds seed .. seed+episodes-1.
  int episodes = 0;
  uint64_t seed = 0;
  std::vector<PolicyMapPanel> panels;  // in the agents' order
};

struct PolicyMapOptions {
  int nx = 64, ny = 64;   // grid cells per axis, 2..1000
  int trajectories = 3;   // evaluation episodes per agent, 0..100
  uint64_t seed = 10000;  // episode i is reset with seed + i (the evaluation seeds)
};

// Whether the environment has a policy map (MountainCar-v0, MountainCarContinuous-v0,
// Pendulum-v1).
bool HasPolicyMap(const std::string& env_id);

// The map of `agents` in `env_id`. InvalidArgumentError for an environment without a map, bad
// options, an agent without `act`, or a tree whose features are out of range.
// Deterministic: the same agents and options give the same map.
absl::StatusOr<PolicyMap> ComputePolicyMap(const std::string& env_id,
                                           const std::vector<MapAgent>& agents,
                                           const PolicyMapOptions& options = {});

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_POLICY_MAP_H_
