// Kept for includes written before the action kinds were merged: fidelity of both kinds is
// core/eval/fidelity.h (ActionFidelity, DatasetActionFidelity, StudentStateActionFidelity).
#ifndef XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_
#define XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_

#include "core/eval/fidelity.h"

#endif  // XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_
