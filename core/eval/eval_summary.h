// The figures of an evaluation from its episode returns, for both action kinds (every instance of
// Evaluate<Space> reads them, so the threshold is read one way).
#ifndef XRL_CORE_EVAL_EVAL_SUMMARY_H_
#define XRL_CORE_EVAL_EVAL_SUMMARY_H_

#include "core/envs/env_spec.h"
#include "core/eval/evaluate.h"

namespace xrl::eval {

// Fills mean, std (population), min, max, reward_threshold and solved of *result from its
// returns (at least one). Without a registered threshold (spec.has_reward_threshold false, as
// Gymnasium registers Pendulum-v1) reward_threshold is 0 and solved false.
void Summarize(const envs::EnvSpec& spec, EvalResult* result);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_EVAL_SUMMARY_H_
