#include "core/eval/fidelity.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/students/r_squared.h"

namespace xrl::eval {
namespace {

// InvalidArgumentError unless both policies are for one environment with the same shapes.
template <rl::ActionSpace Space, typename A, typename B>
absl::Status CheckSameShapes(const A& student, const B& teacher) {
  using Kind = ActionKind<Space>;
  if (student.env_id() != teacher.env_id() || student.obs_dim() != teacher.obs_dim() ||
      Kind::Outputs(student) != Kind::Outputs(teacher)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "student (", student.env_id(), ", ", student.obs_dim(), " obs, ", Kind::Outputs(student),
        " outputs) and teacher (", teacher.env_id(), ", ", teacher.obs_dim(), " obs, ",
        Kind::Outputs(teacher), " outputs) do not share an environment"));
  }
  return absl::OkStatus();
}

}  // namespace

Fidelity<rl::Box> FidelityMeter<rl::Box>::Result() const {
  Fidelity<rl::Box> f;
  f.states = static_cast<int>(teacher_.size()) / dim_;
  double sum = 0.0;
  for (size_t i = 0; i < teacher_.size(); ++i) sum += std::abs(student_[i] - teacher_[i]);
  f.mean_abs_difference = sum / static_cast<double>(teacher_.size());
  f.r_squared = students::RSquared(teacher_, student_, dim_);
  return f;
}

template <rl::ActionSpace Space>
absl::StatusOr<Fidelity<Space>> DatasetFidelity(const typename Space::Policy& student,
                                                const DatasetOf<Space>& teacher_states) {
  using Kind = ActionKind<Space>;
  if (absl::Status s = teacher_states.Validate(); !s.ok()) return s;
  if (teacher_states.size() == 0) return absl::InvalidArgumentError("the dataset has no rows");
  if (student.env_id() != teacher_states.env_id) {
    return absl::InvalidArgumentError(absl::StrCat("student is for ", student.env_id(),
                                                   ", the dataset for ", teacher_states.env_id));
  }
  if (student.obs_dim() != teacher_states.obs_dim ||
      Kind::Outputs(student) != Kind::Outputs(teacher_states)) {
    return absl::InvalidArgumentError("student and dataset shapes differ");
  }
  Actor<Space> actor(Kind::Outputs(student));
  FidelityMeter<Space> meter(Kind::Outputs(student));
  for (int i = 0; i < teacher_states.size(); ++i) {
    meter.Add(actor.Act(student, teacher_states.row(i)), Kind::Label(teacher_states, i));
  }
  return meter.Result();
}

template <rl::ActionSpace Space>
absl::StatusOr<StudentStateResult<Space>> StudentStateFidelity(
    const typename Space::Policy& student, const typename Space::Policy& teacher,
    const EvalConfig& config, const util::CancelToken* cancel) {
  using Kind = ActionKind<Space>;
  if (absl::Status s = CheckSameShapes<Space>(student, teacher); !s.ok()) return s;
  Actor<Space> teacher_actor(Kind::Outputs(teacher));
  FidelityMeter<Space> meter(Kind::Outputs(teacher));
  absl::StatusOr<EvalResult> returns = Evaluate<Space>(
      student, config, cancel, [&](std::span<const float> obs, ActionOf<Space> action) {
        meter.Add(action, teacher_actor.Act(teacher, obs));
      });
  if (!returns.ok()) return returns.status();
  StudentStateResult<Space> out;
  out.fidelity = meter.Result();
  out.student_returns = *std::move(returns);
  return out;
}

template absl::StatusOr<Fidelity<rl::Discrete>> DatasetFidelity<rl::Discrete>(const rl::Policy&,
                                                                              const data::Dataset&);
template absl::StatusOr<Fidelity<rl::Box>> DatasetFidelity<rl::Box>(const rl::ContinuousPolicy&,
                                                                    const data::ContinuousDataset&);
template absl::StatusOr<StudentStateResult<rl::Discrete>> StudentStateFidelity<rl::Discrete>(
    const rl::Policy&, const rl::Policy&, const EvalConfig&, const util::CancelToken*);
template absl::StatusOr<StudentStateResult<rl::Box>> StudentStateFidelity<rl::Box>(
    const rl::ContinuousPolicy&, const rl::ContinuousPolicy&, const EvalConfig&,
    const util::CancelToken*);

}  // namespace xrl::eval
