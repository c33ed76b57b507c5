#include "core/eval/continuous_fidelity.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/eval/evaluate_continuous.h"
#include "core/students/r_squared.h"

namespace xrl::eval {
namespace {

// Fidelity of `student` (row-major n x dim actions) to `teacher`.
ActionFidelity Compare(const std::vector<double>& student, const std::vector<double>& teacher,
                       int dim) {
  ActionFidelity f;
  f.states = static_cast<int>(teacher.size()) / dim;
  double sum = 0.0;
  for (size_t i = 0; i < teacher.size(); ++i) sum += std::abs(student[i] - teacher[i]);
  f.mean_abs_difference = sum / static_cast<double>(teacher.size());
  f.r_squared = students::RSquared(teacher, student, dim);
  return f;
}

absl::Status CheckShapes(const rl::ContinuousPolicy& a, const rl::ContinuousPolicy& b) {
  if (a.env_id() != b.env_id() || a.obs_dim() != b.obs_dim() || a.action_dim() != b.action_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("student (", a.env_id(), ") and teacher (",
                                                   b.env_id(), ") do not share an environment"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<ActionFidelity> DatasetActionFidelity(const rl::ContinuousPolicy& student,
                                                     const data::ContinuousDataset& states) {
  if (absl::Status s = states.Validate(); !s.ok()) return s;
  if (states.size() == 0) return absl::InvalidArgumentError("the dataset has no rows");
  if (student.env_id() != states.env_id) {
    return absl::InvalidArgumentError(
        absl::StrCat("student is for ", student.env_id(), ", the dataset for ", states.env_id));
  }
  const int dim = states.action_dim;
  std::vector<double> predicted, recorded(states.actions.begin(), states.actions.end());
  std::vector<float> a(dim);
  for (int i = 0; i < states.size(); ++i) {
    student.Act(states.row(i), a);
    predicted.insert(predicted.end(), a.begin(), a.end());
  }
  return Compare(predicted, recorded, dim);
}

absl::StatusOr<OnPolicyActionFidelity> StudentStateActionFidelity(
    const rl::ContinuousPolicy& student, const rl::ContinuousPolicy& teacher,
    const EvalConfig& config, const util::CancelToken* cancel) {
  if (absl::Status s = CheckShapes(student, teacher); !s.ok()) return s;
  const int dim = student.action_dim();
  std::vector<double> student_actions, teacher_actions;
  std::vector<float> t(dim);
  absl::StatusOr<EvalResult> returns = EvaluateContinuous(
      student, config, cancel, [&](std::span<const float> obs, std::span<const float> action) {
        teacher.Act(obs, t);
        student_actions.insert(student_actions.end(), action.begin(), action.end());
        teacher_actions.insert(teacher_actions.end(), t.begin(), t.end());
      });
  if (!returns.ok()) return returns.status();
  OnPolicyActionFidelity out;
  out.fidelity = Compare(student_actions, teacher_actions, dim);
  out.student_returns = *std::move(returns);
  return out;
}

}  // namespace xrl::eval
