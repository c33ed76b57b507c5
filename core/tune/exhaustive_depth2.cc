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
#include "core/tune/mountain_car_bound.h"

namespace xrl::tune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Step distances computed by MountainCarStepBound: past the time limit (200) they do not matter.
constexpr int kMountainCarCap = 201;
constexpr int kCheckEvery = 4;

// Node layout of every enumerated tree: 0 root; 1, 2 its children; 3, 4 the left child's leaves
// and 5, 6 the right child's when those are splits. Unused nodes stay in place as unreachable
// leaves, so one layout serves every shape.
constexpr int kNodes = 7;

// An upper bound on the return still to come in an episode that is at `obs` after `elapsed`
// steps and has not ended (see the header for the proofs); +inf when none is known.
using RemainderBound =
    std::function<double(std::span<const float> obs, int elapsed, int max_steps)>;

double NoBound(std::span<const float>, int, int) { return kInf; }

RemainderBound BoundFor(const std::string& env_id, int bound_cells) {
  if (env_id == "MountainCar-v0") {
    std::shared_ptr<const MountainCarStepBound> grid;
    if (bound_cells > 0) {
      grid = std::make_shared<const MountainCarStepBound>(
          MountainCarStepBound::Compute(bound_cells, bound_cells, kMountainCarCap));
    }
    return [grid](std::span<const float> obs, int elapsed, int max_steps) {
      // The position moves at most kMaxSpeed per step; 1e-4 steps of slack absorb the float32
      // rounding of the observed position. Every step until the end gives -1.
      double need =
          std::max(1.0, std::ceil((envs::MountainCar::kGoalPosition - static_cast<double>(obs[0])) /
                                      envs::MountainCar::kMaxSpeed -
                                  1e-4));
      if (grid != nullptr) need = std::max<double>(need, grid->MinSteps(obs[0], obs[1]));
      const double left = max_steps > 0 ? max_steps - elapsed : kInf;
      return -std::min(need, left);
    };
  }
  if (env_id == "CartPole-v1") {
    return [](std::span<const float>, int elapsed, int max_steps) {
      return max_steps > 0 ? max_steps - elapsed : kInf;  // +1 per step, at most the steps left
    };
  }
  if (env_id == "Acrobot-v1") {
    return [](std::span<const float>, int, int) { return 0.0; };  // rewards are <= 0
  }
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
        // Checked every kCheckEvery steps: the bound costs about as much as a step.
        const int elapsed = env_->elapsed_steps();
        if (elapsed % kCheckEvery == 0 &&
            out.total + episode_return + bound_(obs_, elapsed, max_steps) + suffix_[e + 1] <=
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
  int episodes() const { return episodes_; }
  // The bound on the summed return of all episodes.
  double total_bound() const { return suffix_[0]; }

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

using ActionSetTable = std::array<std::array<std::vector<std::array<int, kNodes>>, 2>, 2>;

// [l][r]: the assignments when the left (l) / right (r) child is a split.
ActionSetTable MakeActionSets(int actions) {
  ActionSetTable sets;
  for (int l = 0; l < 2; ++l) {
    for (int r = 0; r < 2; ++r) sets[l][r] = ActionSets(l == 1, r == 1, actions);
  }
  return sets;
}

// The enumeration over `grid` (see the header), adding to out->trees, duplicates, pruned and
// filling out->best. Trees whose total cannot exceed `initial_floor` are pruned or dropped.
absl::Status Enumerate(const std::vector<std::vector<double>>& grid, const ActionSetTable& sets,
                       int keep, double initial_floor, Runner& runner,
                       const util::CancelToken* cancel,
                       const std::function<void(const ExhaustiveProgress&)>& on_progress,
                       ExhaustiveDepth2Result* out) {
  const int dim = static_cast<int>(grid.size());
  const double episodes = runner.episodes();
  // Invariant: out->best and best_totals are sorted by total, descending, earlier trees first
  // among equals, and hold at most `keep` entries.
  std::vector<double> best_totals;
  const auto floor = [&] {
    return static_cast<int>(best_totals.size()) < keep
               ? initial_floor
               : std::max(initial_floor, best_totals.back());
  };
  CompactTree tree;
  tree.nodes.assign(kNodes, CompactNode{});
  int roots = 0;
  for (const std::vector<double>& g : grid) roots += static_cast<int>(g.size());
  int roots_done = 0;
  for (int f0 = 0; f0 < dim; ++f0) {
    for (int i0 = 0; i0 < static_cast<int>(grid[f0].size()); ++i0) {
      tree.nodes[0] = {f0, grid[f0][i0], 1, 2, 0};
      const std::vector<ChildShape> lefts = ChildShapes(grid, f0, i0, true);
      const std::vector<ChildShape> rights = ChildShapes(grid, f0, i0, false);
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
            ++out->trees;
            const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const auto& e) {
              for (int n = 1; n < kNodes; ++n) {
                if ((e.second >> n & 1u) && e.first[n] != set[n]) return false;
              }
              return true;
            });
            if (duplicate) {
              ++out->duplicates;
              continue;
            }
            for (int n = 1; n < kNodes; ++n) tree.nodes[n].action = set[n];
            const Runner::Outcome o = runner.Run(tree, floor());
            seen.push_back({set, o.reached});
            if (!o.complete) {
              ++out->pruned;
              continue;
            }
            if (o.total <= floor()) continue;
            const auto at = std::upper_bound(best_totals.begin(), best_totals.end(), o.total,
                                             std::greater<double>());
            const auto index = at - best_totals.begin();
            best_totals.insert(at, o.total);
            out->best.insert(out->best.begin() + index, {tree.Reachable(), o.total / episodes});
            if (static_cast<int>(best_totals.size()) > keep) {
              best_totals.pop_back();
              out->best.pop_back();
            }
          }
        }
      }
      ++roots_done;
      if (on_progress) {
        on_progress({roots_done, roots, out->trees,
                     out->best.empty() ? -kInf : out->best.front().search_return});
      }
    }
  }
  return absl::OkStatus();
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
  if (bound_cells != 0 && (bound_cells < 2 || bound_cells > 20000)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "bound_cells = ", bound_cells, " is out of range: allowed 0 (off) or 2..20000"));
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
  if (cancel != nullptr && cancel->cancelled()) {
    return absl::CancelledError("exhaustive search cancelled");
  }
  Runner runner(std::move(*env), options.search_episodes, options.search_seed,
                options.prune ? BoundFor(spec.id, options.bound_cells) : NoBound);
  const ActionSetTable sets = MakeActionSets(actions);
  double initial_floor = -kInf;
  if (options.prune && options.warm_start && options.grid_size >= 4) {
    // Every other threshold: an eighth of the trees, all of them also in the full enumeration,
    // so the full one's keep-th best is at least this one's. Trees scoring exactly that much
    // must still enter, hence the next double below.
    std::vector<std::vector<double>> coarse(dim);
    for (int f = 0; f < dim; ++f) {
      for (int j = 0; j < options.grid_size; j += 2) coarse[f].push_back(result.grid[f][j]);
    }
    ExhaustiveDepth2Result warm;
    absl::Status s = Enumerate(coarse, sets, options.keep, -kInf, runner, cancel, nullptr, &warm);
    if (!s.ok()) return s;
    if (static_cast<int>(warm.best.size()) == options.keep) {
      initial_floor =
          std::nextafter(warm.best.back().search_return * options.search_episodes, -kInf);
    }
  }
  absl::Status s = Enumerate(result.grid, sets, options.keep, initial_floor, runner, cancel,
                             on_progress, &result);
  if (!s.ok()) return s;
  result.steps = runner.steps();
  result.return_bound = runner.total_bound() / options.search_episodes;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace xrl::tune
