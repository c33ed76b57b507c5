#include "core/tune/return_evaluator.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

namespace xrl::tune {

ReturnEvaluator::ReturnEvaluator(std::unique_ptr<envs::Env> env, int episodes, uint64_t seed)
    : env_(std::move(env)), episodes_(episodes), seed_(seed), obs_(env_->obs_dim()) {}

absl::StatusOr<ReturnEvaluator> ReturnEvaluator::Create(std::string_view env_id, int episodes,
                                                        uint64_t seed) {
  if (episodes < 1 || episodes > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("episodes = ", episodes, " is out of range: allowed 1..100000"));
  }
  absl::StatusOr<std::unique_ptr<envs::Env>> env = envs::MakeEnv(env_id);
  if (!env.ok()) return env.status();
  return ReturnEvaluator(std::move(*env), episodes, seed);
}

absl::Status ReturnEvaluator::Check(const CompactTree& tree) const {
  const int count = static_cast<int>(tree.nodes.size());
  if (count == 0) return absl::InvalidArgumentError("the tree has no nodes");
  for (int i = 0; i < count; ++i) {
    const CompactNode& n = tree.nodes[i];
    if (n.feature >= 0) {
      if (n.feature >= obs_dim() || n.left <= i || n.right <= i || n.left >= count ||
          n.right >= count) {
        return absl::InvalidArgumentError(absl::StrCat("tree node ", i, " is malformed"));
      }
    } else if (n.action < 0 || n.action >= num_actions()) {
      return absl::InvalidArgumentError(absl::StrCat("tree node ", i, " has action ", n.action,
                                                     ": allowed 0..", num_actions() - 1));
    }
  }
  return absl::OkStatus();
}

double ReturnEvaluator::ReturnCeiling() const {
  if (spec().id == "CartPole-v1" && env_->max_episode_steps() > 0) {
    return env_->max_episode_steps();
  }
  return std::numeric_limits<double>::infinity();
}

double ReturnEvaluator::MeanReturn(const CompactTree& tree, std::vector<float>* visited) {
  return Run(tree, visited, -std::numeric_limits<double>::infinity());
}

double ReturnEvaluator::MeanReturnAbove(const CompactTree& tree, double floor) {
  return Run(tree, nullptr, floor);
}

double ReturnEvaluator::Run(const CompactTree& tree, std::vector<float>* visited, double floor) {
  // What a step may still add at most: r_max per step up to the time limit when r_max > 0; 0 when
  // r_max <= 0 (an episode may end at its next step); no bound (+inf) otherwise.
  const double r_max = spec().max_step_reward;
  const int limit = env_->max_episode_steps();
  const bool bounded = floor > -std::numeric_limits<double>::infinity() &&
                       (r_max <= 0.0 || (std::isfinite(r_max) && limit > 0));
  const double per_step = r_max > 0.0 ? r_max : 0.0;
  const double floor_total = floor * episodes_;
  double total = 0.0;
  for (int e = 0; e < episodes_; ++e) {
    env_->Reset(seed_ + static_cast<uint64_t>(e), obs_);
    double episode_return = 0.0;  // summed per episode, then over episodes: Evaluate's order
    for (int t = 1;; ++t) {
      if (visited != nullptr) visited->insert(visited->end(), obs_.begin(), obs_.end());
      const envs::StepResult r = env_->Step(tree.Act(obs_), obs_);
      episode_return += r.reward;
      if (r.terminated || r.truncated) break;
      if (bounded) {
        const double rest = per_step > 0.0
                                ? per_step * (static_cast<double>(limit - t) +
                                              static_cast<double>(limit) * (episodes_ - e - 1))
                                : 0.0;
        const double best_total = total + episode_return + rest;
        if (best_total < floor_total) {
          const double v = best_total / episodes_;
          if (v < floor) return v;
        }
      }
    }
    total += episode_return;
  }
  return total / episodes_;
}

}  // namespace xrl::tune
