#include "core/tune/exhaustive_depth2.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/envs/mountain_car.h"
#include "core/envs/registry.h"

namespace xrl::tune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Node layout of every enumerated tree: 0 root; 1, 2 its children; 3, 4 the left child's leaves
// and 5, 6 the right child's when those are splits. Unused nodes stay in place as unreachable
// leaves, so one layout serves every shape.
constexpr int kNodes = 7;

// An upper bound on the return still to come in an episode that is at `obs` after `elapsed`
// steps and has not ended (see the header for the proofs); +inf when none is known.
using RemainderBound = double (*)(std::span<const float> obs, int elapsed, int max_steps);

double MountainCarRemainder(std::span<const float> obs, int elapsed, int max_steps) {
  // The position moves at most kMaxSpeed per step; 1e-4 steps of slack absorb the float32
  // rounding of the observed position. Every step until the end gives -1.
  const double need =
      std::max(1.0, std::ceil((envs::MountainCar::kGoalPosition - static_cast<double>(obs[0])) /
                                  envs::MountainCar::kMaxSpeed -
                              1e-4));
  const double left = max_steps > 0 ? max_steps - elapsed : kInf;
  return -std::min(need, left);
}

double CartPoleRemainder(std::span<const float>, int elapsed, int max_steps) {
  return max_steps > 0 ? max_steps - elapsed : kInf;  // +1 per step, at most the steps left
}

double AcrobotRemainder(std::span<const float>, int, int) { return 0.0; }  // rewards are <= 0

double NoBound(std::span<const float>, int, int) { return kInf; }

RemainderBound BoundFor(const std::string& env_id) {
  if (env_id == "MountainCar-v0") return MountainCarRemainder;
  if (env_id == "CartPole-v1") return CartPoleRemainder;
  if (env_id == "Acrobot-v1") return AcrobotRemainder;
  return NoBound;
}

// Simulates trees over the search set with optional early stopping.
class Runner {
 public:
  Runner(std::unique_ptr<envs::Env> env, int episodes, uint64_t seed, RemainderBound bound)
      : env_(std::move(env)),
        episodes_(episodes),
        seed_(seed),
        bound_(bound),
        obs_(env_->obs_dim()),
        suffix_(episodes + 1, 0.0) {
    // suffix_[e]: the bound on the returns of episodes e.. from their start states.
    for (int e = episodes - 1; e >= 0; --e) {
      env_->Reset(seed_ + static_cast<uint64_t>(e), obs_);
      suffix_[e] = suffix_[e + 1] + bound_(obs_, 0, env_->max_episode_steps());
    }
  }

  struct Outcome {
    bool complete = false;
    double total = 0.0;    // summed return (of the episodes run, if not complete)
    uint32_t reached = 0;  // bit i: node i was reached as a leaf
  };

  // Stops as soon as the total cannot exceed `floor` (-inf: never).
  Outcome Run(const CompactTree& tree, double floor) {
    Outcome out;
    const int max_steps = env_->max_episode_steps();
    for (int e = 0; e < episodes_; ++e) {
      env_->Reset(seed_ + static_cast<uint64_t>(e), obs_);
      double episode_return = 0.0;
      while (true) {
        const int leaf = tree.Leaf(obs_);
        out.reached |= 1u << leaf;
        const envs::StepResult r = env_->Step(tree.nodes[leaf].action, obs_);
        ++steps_;
        episode_return += r.reward;
        if (r.terminated || r.truncated) break;
        if (out.total + episode_return + bound_(obs_, env_->elapsed_steps(), max_steps) +
                suffix_[e + 1] <=
            floor) {
          out.total += episode_return;
          return out;
        }
      }
      out.total += episode_return;
      if (e + 1 < episodes_ && out.total + suffix_[e + 1] <= floor) return out;
    }
    out.complete = true;
    return out;
  }

  int64_t steps() const { return steps_; }

 private:
  std::unique_ptr<envs::Env> env_;
  int episodes_;
  uint64_t seed_;
  RemainderBound bound_;
  std::vector<float> obs_;
  std::vector<double> suffix_;
  int64_t steps_ = 0;
};

// One child of the root: a leaf (feature -1) or a split with a grid threshold.
struct ChildShape {
  int feature = -1;
  double threshold = 0.0;
};

std::vector<ChildShape> ChildShapes(const std::vector<std::vector<double>>& grid, int root_feature,
                                    int root_index, bool left) {
  std::vector<ChildShape> shapes = {{-1, 0.0}};
  for (int f = 0; f < static_cast<int>(grid.size()); ++f) {
    for (int j = 0; j < static_cast<int>(grid[f].size()); ++j) {
      // On the root's feature only a threshold inside the child's side splits it.
      if (f == root_feature && (left ? j >= root_index : j <= root_index)) continue;
      shapes.push_back({f, grid[f][j]});
    }
  }
  return shapes;
}

// Sets `tree`'s child at `node` (1 or 2) to `shape`, its leaves at node 2 * node + 1, + 2.
void SetChild(CompactTree& tree, int node, const ChildShape& shape) {
  CompactNode& n = tree.nodes[node];
  n.feature = shape.feature;
  n.threshold = shape.threshold;
  n.left = shape.feature >= 0 ? 2 * node + 1 : -1;
  n.right = shape.feature >= 0 ? 2 * node + 2 : -1;
}

// The leaf-action assignments of a shape: for a leaf child one action, for a split child two
// different ones. Each entry: actions of nodes 1..6 (unused entries 0).
std::vector<std::array<int, kNodes>> ActionSets(bool left_split, bool right_split, int actions) {
  std::vector<std::array<int, kNodes>> out;
  auto sides = [&](bool split) {
    std::vector<std::pair<int, int>> s;
    for (int a = 0; a < actions; ++a) {
      if (!split) {
        s.push_back({a, -1});
        continue;
      }
      for (int b = 0; b < actions; ++b) {
        if (a != b) s.push_back({a, b});
      }
    }
    return s;
  };
  for (const auto& [l0, l1] : sides(left_split)) {
    for (const auto& [r0, r1] : sides(right_split)) {
      if (!left_split && !right_split && l0 == r0) continue;  // a constant tree
      std::array<int, kNodes> set{};
      if (left_split) {
        set[3] = l0;
        set[4] = l1;
      } else {
        set[1] = l0;
      }
      if (right_split) {
        set[5] = r0;
        set[6] = r1;
      } else {
        set[2] = r0;
      }
      out.push_back(set);
    }
  }
  return out;
}

}  // namespace

absl::Status ExhaustiveDepth2Options::Validate() const {
  if (search_episodes < 1 || search_episodes > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("search_episodes = ", search_episodes, " is out of range: allowed 1..100000"));
  }
  if (grid_size < 2 || grid_size > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid_size = ", grid_size, " is out of range: allowed 2..1000"));
  }
  if (keep < 1 || keep > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("keep = ", keep, " is out of range: allowed 1..1000"));
  }
  if (low.size() != high.size()) {
    return absl::InvalidArgumentError("low and high must have the same length");
  }
  for (size_t f = 0; f < low.size(); ++f) {
    if (!std::isfinite(low[f]) || !std::isfinite(high[f]) || !(low[f] < high[f])) {
      return absl::InvalidArgumentError(
          absl::StrCat("low[", f, "] < high[", f, "] must hold with both finite"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<ExhaustiveDepth2Result> ExhaustiveDepth2(
    const ExhaustiveDepth2Options& options, const util::CancelToken* cancel,
    const std::function<void(const ExhaustiveProgress&)>& on_progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> env = envs::MakeEnv(options.env_id);
  if (!env.ok()) return env.status();
  const envs::EnvSpec& spec = (*env)->spec();
  const int dim = spec.obs_dim();
  const int actions = spec.num_actions();
  if (actions > kNodes) return absl::InvalidArgumentError("too many actions for this search");
  std::vector<double> low = options.low, high = options.high;
  if (low.empty()) {
    for (int f = 0; f < dim; ++f) {
      low.push_back(spec.observation_space.low[f]);
      high.push_back(spec.observation_space.high[f]);
      if (!std::isfinite(low.back()) || !std::isfinite(high.back())) {
        return absl::InvalidArgumentError(
            absl::StrCat("feature ", f, " of ", spec.id, " is unbounded: give low and high"));
      }
    }
  } else if (static_cast<int>(low.size()) != dim) {
    return absl::InvalidArgumentError(absl::StrCat("low and high have ", low.size(), " entries, ",
                                                   spec.id, " has ", dim, " features"));
  }

  ExhaustiveDepth2Result result;
  result.grid.resize(dim);
  for (int f = 0; f < dim; ++f) {
    const double cell = (high[f] - low[f]) / options.grid_size;
    for (int j = 0; j < options.grid_size; ++j) result.grid[f].push_back(low[f] + (j + 0.5) * cell);
  }
  Runner runner(std::move(*env), options.search_episodes, options.search_seed,
                options.prune ? BoundFor(spec.id) : NoBound);
  const double episodes = options.search_episodes;

  // Invariant: result.best is sorted by total, descending, earlier trees first among equals.
  std::vector<double> best_totals;
  auto floor = [&] {
    return static_cast<int>(best_totals.size()) < options.keep ? -kInf : best_totals.back();
  };
  // sets[l][r]: the assignments when the left (l) / right (r) child is a split.
  std::vector<std::array<int, kNodes>> sets[2][2];
  for (int l = 0; l < 2; ++l) {
    for (int r = 0; r < 2; ++r) sets[l][r] = ActionSets(l == 1, r == 1, actions);
  }
  CompactTree tree;
  tree.nodes.assign(kNodes, CompactNode{});
  const int roots = dim * options.grid_size;
  int roots_done = 0;
  for (int f0 = 0; f0 < dim; ++f0) {
    for (int i0 = 0; i0 < options.grid_size; ++i0) {
      tree.nodes[0] = {f0, result.grid[f0][i0], 1, 2, 0};
      const std::vector<ChildShape> lefts = ChildShapes(result.grid, f0, i0, true);
      const std::vector<ChildShape> rights = ChildShapes(result.grid, f0, i0, false);
      for (const ChildShape& l : lefts) {
        if (cancel != nullptr && cancel->cancelled()) {
          return absl::CancelledError("exhaustive search cancelled");
        }
        SetChild(tree, 1, l);
        for (const ChildShape& r : rights) {
          SetChild(tree, 2, r);
          // Evaluated assignments of this shape and the leaves each reached.
          std::vector<std::pair<std::array<int, kNodes>, uint32_t>> seen;
          for (const std::array<int, kNodes>& set : sets[l.feature >= 0][r.feature >= 0]) {
            ++result.trees;
            const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const auto& s) {
              for (int n = 1; n < kNodes; ++n) {
                if ((s.second >> n & 1u) && s.first[n] != set[n]) return false;
              }
              return true;
            });
            if (duplicate) {
              ++result.duplicates;
              continue;
            }
            for (int n = 1; n < kNodes; ++n) tree.nodes[n].action = set[n];
            const Runner::Outcome out = runner.Run(tree, floor());
            seen.push_back({set, out.reached});
            if (!out.complete) {
              ++result.pruned;
              continue;
            }
            if (out.total <= floor()) continue;
            const auto at = std::upper_bound(best_totals.begin(), best_totals.end(), out.total,
                                             std::greater<double>());
            const auto index = at - best_totals.begin();
            best_totals.insert(at, out.total);
            result.best.insert(result.best.begin() + index,
                               {tree.Reachable(), out.total / episodes});
            if (static_cast<int>(best_totals.size()) > options.keep) {
              best_totals.pop_back();
              result.best.pop_back();
            }
          }
        }
      }
      ++roots_done;
      if (on_progress) {
        on_progress({roots_done, roots, result.trees,
                     result.best.empty() ? -kInf : result.best.front().search_return});
      }
    }
  }
  result.steps = runner.steps();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace xrl::tune
