#include "core/eval/eval_summary.h"

#include <algorithm>
#include <cmath>

namespace xrl::eval {

void Summarize(const envs::EnvSpec& spec, EvalResult* result) {
  const double n = static_cast<double>(result->returns.size());
  double sum = 0.0;
  for (double r : result->returns) sum += r;
  result->mean = sum / n;
  double sq = 0.0;
  for (double r : result->returns) sq += (r - result->mean) * (r - result->mean);
  result->std = std::sqrt(sq / n);
  result->min = *std::min_element(result->returns.begin(), result->returns.end());
  result->max = *std::max_element(result->returns.begin(), result->returns.end());
  result->reward_threshold = spec.has_reward_threshold ? spec.reward_threshold : 0.0;
  result->solved = spec.has_reward_threshold && result->mean >= spec.reward_threshold;
}

}  // namespace xrl::eval
