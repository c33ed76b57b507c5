#include "core/tune/return_evaluator.h"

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
  double total = 0.0;
  for (int e = 0; e < episodes_; ++e) {
    env_->Reset(seed_ + static_cast<uint64_t>(e), obs_);
    double episode_return = 0.0;  // summed per episode, then over episodes: Evaluate's order
    while (true) {
      if (visited != nullptr) visited->insert(visited->end(), obs_.begin(), obs_.end());
      const envs::StepResult r = env_->Step(tree.Act(obs_), obs_);
      episode_return += r.reward;
      if (r.terminated || r.truncated) break;
    }
    total += episode_return;
  }
  return total / episodes_;
}

}  // namespace xrl::tune
