#include "core/eval/fidelity.h"

namespace xrl::eval {

absl::StatusOr<double> DatasetAgreement(const rl::Policy& student,
                                        const data::Dataset& teacher_states) {
  if (teacher_states.size() == 0) return absl::InvalidArgumentError("dataset has no rows");
  if (teacher_states.env_id != student.env_id()) {
    return absl::InvalidArgumentError("dataset and student belong to different environments");
  }
  int agree = 0;
  for (int i = 0; i < teacher_states.size(); ++i) {
    agree += student.Act(teacher_states.row(i)) == teacher_states.actions[i];
  }
  return static_cast<double>(agree) / teacher_states.size();
}

absl::StatusOr<OnPolicyFidelity> StudentStateAgreement(const rl::Policy& student,
                                                       const rl::Policy& teacher,
                                                       const EvalConfig& config,
                                                       const util::CancelToken* cancel) {
  if (student.env_id() != teacher.env_id()) {
    return absl::InvalidArgumentError("student and teacher belong to different environments");
  }
  OnPolicyFidelity out;
  int agree = 0;
  absl::StatusOr<EvalResult> returns =
      Evaluate(student, config, cancel, [&](std::span<const float> obs, int action) {
        agree += teacher.Act(obs) == action;
        ++out.states;
      });
  if (!returns.ok()) return returns.status();
  out.student_returns = *std::move(returns);
  out.agreement = static_cast<double>(agree) / out.states;
  return out;
}

}  // namespace xrl::eval
