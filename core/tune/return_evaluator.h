// Mean undiscounted return of a tree over a fixed set of episodes (the tuners' "search set"):
// one environment instance reused for every call, the tree read through CompactTree's
// allocation-free Act, no per-step virtual policy call and no allocation per evaluation.
#ifndef XRL_CORE_TUNE_RETURN_EVALUATOR_H_
#define XRL_CORE_TUNE_RETURN_EVALUATOR_H_

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env.h"
#include "core/tune/compact_tree.h"

namespace xrl::tune {

// Not thread-safe (it owns one environment); give each thread its own. Movable.
class ReturnEvaluator {
 public:
  // Episode i (0 <= i < episodes) is reset with seed + i, as eval::Evaluate does, so a tree
  // scores here exactly what Evaluate reports for {episodes, seed}. InvalidArgumentError for an
  // unknown env, and unless 1 <= episodes <= 100000.
  static absl::StatusOr<ReturnEvaluator> Create(std::string_view env_id, int episodes,
                                                uint64_t seed);

  // InvalidArgumentError naming the node unless every split's feature is in [0, obs_dim) and
  // every leaf's action in [0, num_actions): the precondition of the calls below.
  absl::Status Check(const CompactTree& tree) const;

  // Mean return of `tree` over the episodes. With `visited`, also appends every observation the
  // tree acts on, row-major (obs_dim() floats per row), in episode and step order.
  // Precondition: Check(tree) is OK.
  double MeanReturn(const CompactTree& tree, std::vector<float>* visited = nullptr);

  // The same mean when it is at least `floor`. Below it, some value v with mean <= v < floor:
  // the rollouts stop once the largest return the remaining steps could still add (at most
  // EnvSpec::max_step_reward per step within the time limit, nothing more where that is <= 0)
  // cannot lift the mean to `floor`. A search that only needs to know whether a candidate beats
  // `floor` (or where it ranks among those above it) gets the same answer for less work: a
  // candidate stuck at Acrobot-v1's 500-step limit is dropped after a few episodes. No stop for
  // floor = -inf, or where the bound is +inf. Precondition: Check(tree) is OK.
  double MeanReturnAbove(const CompactTree& tree, double floor);

  // An upper bound on any tree's mean return that some tree can reach: CartPole-v1's time limit
  // (+1 per step); +inf for the others (their bounds are not attainable).
  double ReturnCeiling() const;

  int episodes() const { return episodes_; }
  uint64_t seed() const { return seed_; }
  int obs_dim() const { return env_->obs_dim(); }
  int num_actions() const { return env_->num_actions(); }
  const envs::EnvSpec& spec() const { return env_->spec(); }

 private:
  ReturnEvaluator(std::unique_ptr<envs::Env> env, int episodes, uint64_t seed);
  double Run(const CompactTree& tree, std::vector<float>* visited, double floor);

  std::unique_ptr<envs::Env> env_;
  int episodes_;
  uint64_t seed_;
  std::vector<float> obs_;  // scratch, obs_dim() entries
};

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_RETURN_EVALUATOR_H_
