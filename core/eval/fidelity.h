// Fidelity: how often a student takes the teacher's action.
#ifndef XRL_CORE_EVAL_FIDELITY_H_
#define XRL_CORE_EVAL_FIDELITY_H_

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/eval/evaluate.h"
#include "core/rl/policy.h"

namespace xrl::eval {

// Fraction of rows of `teacher_states` (a dataset the teacher labelled, ideally held out from the
// student's training data) where the student's action equals the recorded one.
absl::StatusOr<double> DatasetAgreement(const rl::Policy& student,
                                        const data::Dataset& teacher_states);

struct OnPolicyFidelity {
  double agreement = 0.0;  // over every state the student visited
  int states = 0;
  EvalResult student_returns;  // the same rollouts' returns
};

// Rolls the student out greedily (episodes as in Evaluate) and, in every state it visits, asks the
// teacher for its action.
absl::StatusOr<OnPolicyFidelity> StudentStateAgreement(const rl::Policy& student,
                                                       const rl::Policy& teacher,
                                                       const EvalConfig& config,
                                                       const util::CancelToken* cancel = nullptr);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_FIDELITY_H_
