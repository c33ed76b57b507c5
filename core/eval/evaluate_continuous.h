// Kept for includes written before the action kinds were merged: evaluation of both kinds is
// core/eval/evaluate.h (EvaluateContinuous is declared there).
#ifndef XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_
#define XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_

#include "core/eval/evaluate.h"

#endif  // XRL_CORE_EVAL_EVALUATE_CONTINUOUS_H_
