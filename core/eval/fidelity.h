// Fidelity: how closely a student imitates its teacher, measured as its action kind allows. For
// discrete actions, how often the student takes the teacher's action; for continuous actions
// (there is no "same action" for real-valued controls) the distance between the two actions.
#ifndef XRL_CORE_EVAL_FIDELITY_H_
#define XRL_CORE_EVAL_FIDELITY_H_

#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/eval/action_kind.h"
#include "core/eval/evaluate.h"
#include "core/rl/action_space.h"
#include "core/util/cancel_token.h"

namespace xrl::eval {

// The fit-quality figures of the kind.
template <rl::ActionSpace Space>
struct Fidelity;

template <>
struct Fidelity<rl::Discrete> {
  // Fraction of states (weighted, where weights were given) where the student's action equals
  // the teacher's.
  double agreement = 0.0;
  int states = 0;
};

template <>
struct Fidelity<rl::Box> {
  // Mean over states and action components of |student action - teacher action| (both the
  // policies' Act: clipped to the action box), in the action's units (newton metres, force units).
  double mean_abs_difference = 0.0;
  // R^2 of the student's actions as predictions of the teacher's (scikit-learn's r2_score,
  // averaged over components): 1 is perfect, 0 no better than the teacher's mean action.
  double r_squared = 0.0;
  int states = 0;
};

// Accumulates Fidelity<Space> over (student action, teacher action) pairs.
template <rl::ActionSpace Space>
class FidelityMeter;

template <>
class FidelityMeter<rl::Discrete> {
 public:
  explicit FidelityMeter(int /*outputs*/) {}
  void Add(int student, int teacher, double weight = 1.0) {
    total_ += weight;
    if (student == teacher) agree_ += weight;
    ++states_;
  }
  // agreement is 0 when no weight was added.
  Fidelity<rl::Discrete> Result() const { return {total_ > 0.0 ? agree_ / total_ : 0.0, states_}; }

 private:
  double agree_ = 0.0;
  double total_ = 0.0;
  int states_ = 0;
};

template <>
class FidelityMeter<rl::Box> {
 public:
  // `outputs`: action components per action.
  explicit FidelityMeter(int outputs) : dim_(outputs) {}
  void Add(std::span<const float> student, std::span<const float> teacher) {
    student_.insert(student_.end(), student.begin(), student.end());
    teacher_.insert(teacher_.end(), teacher.begin(), teacher.end());
  }
  // Precondition: at least one pair was added.
  Fidelity<rl::Box> Result() const;

 private:
  int dim_;
  std::vector<double> student_, teacher_;  // row-major, dim_ per pair
};

// Over the rows of `teacher_states` (a dataset the teacher labelled, ideally held out from the
// student's training data): the student's action in each row against the recorded one.
// InvalidArgumentError for an invalid or empty dataset, or one of another environment.
template <rl::ActionSpace Space>
absl::StatusOr<Fidelity<Space>> DatasetFidelity(const typename Space::Policy& student,
                                                const DatasetOf<Space>& teacher_states);

template <rl::ActionSpace Space>
struct StudentStateResult {
  Fidelity<Space> fidelity;    // over every state the student visited
  EvalResult student_returns;  // the same rollouts' returns
};

// Rolls the student out greedily (episodes as in Evaluate) and, in every state it visits,
// compares its action with the teacher's. InvalidArgumentError when the two policies do not
// share an environment and its shapes.
template <rl::ActionSpace Space>
absl::StatusOr<StudentStateResult<Space>> StudentStateFidelity(
    const typename Space::Policy& student, const typename Space::Policy& teacher,
    const EvalConfig& config, const util::CancelToken* cancel = nullptr);

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_FIDELITY_H_
