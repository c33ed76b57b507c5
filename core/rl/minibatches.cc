#include "core/rl/minibatches.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace xrl::rl {

bool ForEachMinibatch(const RolloutBuffer& rollout, const GaeOutputs& gae, const PpoConfig& config,
                      random::Pcg64& rng, const util::CancelToken* cancel,
                      const std::function<MinibatchLosses(const Minibatch&)>& update,
                      TrainProgress* progress) {
  const int size = rollout.size();
  std::vector<int> order(size);
  std::iota(order.begin(), order.end(), 0);
  int batches = 0;
  MinibatchLosses sum;
  Minibatch mb;
  for (int epoch = 0; epoch < config.n_epochs; ++epoch) {
    for (int i = size - 1; i > 0; --i) {
      std::swap(order[i], order[rng.NextUint64() % static_cast<uint64_t>(i + 1)]);
    }
    for (int start = 0; start < size; start += config.batch_size) {
      if (cancel != nullptr && cancel->cancelled()) return false;
      const int b = std::min(config.batch_size, size - start);
      mb.obs.resize(rollout.obs.rows(), b);
      mb.indices.assign(order.begin() + start, order.begin() + start + b);
      mb.old_log_probs.resize(b);
      mb.advantages.resize(b);
      mb.returns.resize(b);
      for (int k = 0; k < b; ++k) {
        const int i = mb.indices[k];
        mb.obs.col(k) = rollout.obs.col(i);
        mb.old_log_probs[k] = rollout.log_probs[i];
        mb.advantages[k] = static_cast<float>(gae.advantages[i]);
        mb.returns[k] = static_cast<float>(gae.returns[i]);
      }
      if (config.normalize_advantage && b > 1) {
        double mean = 0.0;
        for (float a : mb.advantages) mean += a;
        mean /= b;
        double var = 0.0;
        for (float a : mb.advantages) var += (a - mean) * (a - mean);
        const double sd = std::sqrt(var / (b - 1));
        for (float& a : mb.advantages) a = static_cast<float>((a - mean) / (sd + 1e-8));
      }
      const MinibatchLosses loss = update(mb);
      sum.policy_loss += loss.policy_loss;
      sum.value_loss += loss.value_loss;
      sum.entropy += loss.entropy;
      sum.approx_kl += loss.approx_kl;
      sum.clip_fraction += loss.clip_fraction;
      ++batches;
    }
  }
  progress->policy_loss = sum.policy_loss / batches;
  progress->value_loss = sum.value_loss / batches;
  progress->entropy = sum.entropy / batches;
  progress->approx_kl = sum.approx_kl / batches;
  progress->clip_fraction = sum.clip_fraction / batches;
  return true;
}

}  // namespace xrl::rl
