// xrl's own PPO teachers as ONNX models in the op subset OnnxPolicy / OnnxContinuousPolicy import,
// so export -> import is a round trip: input "obs" float [N, F]; the observation normaliser (if
// any) as Sub, Div and Clip nodes; the actor as Gemm layers (transB) with Tanh or Relu between.
// A discrete teacher's output is "logits" float [N, A] (argmax = xrl's action); a Gaussian
// teacher's is "action" float [N, D], the actor's mean clipped to the action box (Clip), which is
// GaussianPpoTeacher::Act (the log standard deviation and the critic are not exported). IR
// version 8, opset 17; env_id, feature and action names, the teacher kind ("ppo" or
// "gaussian_ppo") and the xrl version in metadata_props.
#ifndef XRL_CORE_EXPORT_TEACHER_EXPORT_H_
#define XRL_CORE_EXPORT_TEACHER_EXPORT_H_

#include <string>

#include "absl/status/statusor.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_teacher.h"

namespace xrl::exports {

// The serialised ModelProto, checked by the ONNX checker (InternalError if it refuses: an xrl
// bug); the same teacher gives the same bytes. The normaliser's statistics are rounded to
// float32, and the network runs in float32 as xrl's does, so the imported model's actions equal
// xrl's except where two logits are closer than float32 rounding.
absl::StatusOr<std::string> TeacherToOnnx(const rl::PpoTeacher& teacher);
// The same for a Gaussian teacher: its float32 mean, clipped, equals Act's. FailedPrecondition for
// an action box whose components have different bounds (none is registered).
absl::StatusOr<std::string> TeacherToOnnx(const rl::GaussianPpoTeacher& teacher);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_TEACHER_EXPORT_H_
