// Fidelity of a continuous-action student to its teacher: distances between actions rather than
// agreement rates (there is no "same action" for real-valued controls).
#ifndef XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_
#define XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_

#include "absl/status/statusor.h"
#include "core/data/continuous_dataset.h"
#include "core/eval/evaluate.h"
#include "core/rl/continuous_policy.h"
#include "core/util/cancel_token.h"

namespace xrl::eval {

struct ActionFidelity {
  // Mean over states and action components of |student action - teacher action| (both the
  // policies' Act: clipped to the action box), in the action's units (newton metres, force units).
  double mean_abs_difference = 0.0;
  // R^2 of the student's actions as predictions of the teacher's (scikit-learn's r2_score,
  // averaged over components): 1 is perfect, 0 no better than the teacher's mean action.
  double r_squared = 0.0;
  int states = 0;
};

// Over the rows of `teacher_states` (states the teacher visited, labelled with its actions).
absl::StatusOr<ActionFidelity> DatasetActionFidelity(const rl::ContinuousPolicy& student,
                                                     const data::ContinuousDataset& teacher_states);

struct OnPolicyActionFidelity {
  ActionFidelity fidelity;     // over every state the student visited
  EvalResult student_returns;  // the same rollouts' returns
};

// Rolls the student out greedily (episodes as in EvaluateContinuous) and, in every state it
// visits, compares its action with the teacher's.
absl::StatusOr<OnPolicyActionFidelity> StudentStateActionFidelity(
    const rl::ContinuousPolicy& student, const rl::ContinuousPolicy& teacher,
    const EvalConfig& config, const util::CancelToken* cancel = nullptr);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_CONTINUOUS_FIDELITY_H_
