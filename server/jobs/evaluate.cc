// Evaluate jobs: a teacher or student over whole episodes; a distilled student's fidelity to its
// teacher on the states it visits (agreement for discrete actions, action distance and R^2 for
// continuous ones).
#include "core/eval/evaluate.h"

#include "core/eval/continuous_fidelity.h"
#include "core/eval/evaluate_continuous.h"
#include "core/eval/fidelity.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

eval::EvalConfig ConfigOf(const v1::EvaluateSpec& spec) {
  eval::EvalConfig c;
  if (spec.has_episodes()) c.episodes = spec.episodes();
  if (spec.has_seed()) c.seed = spec.seed();
  return c;
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup& lookup) {
  const v1::EvaluateSpec& in = spec.evaluate();
  absl::StatusOr<JobRecord> policy =
      Reference(lookup, "evaluate.policy", in.policy(), {"train", "import", "distill"});
  if (!policy.ok()) return policy.status();
  const eval::EvalConfig config = ConfigOf(in);
  if (absl::Status s = config.Validate(); !s.ok()) return FieldPath("evaluate", s);
  ValidatedSpec out;
  v1::EvaluateSpec* e = out.spec.mutable_evaluate();
  e->set_policy(in.policy());
  e->set_episodes(config.episodes);
  e->set_seed(config.seed);
  out.refs = {in.policy()};
  if (policy->kind != JobKindId::kDistill) {
    e->set_env_id(TeacherEnvId(*policy));
  } else {
    e->set_env_id(policy->spec.distill().env_id());
    e->set_teacher(policy->spec.distill().teacher());
    if (!e->teacher().empty()) out.refs.push_back(e->teacher());
  }
  return out;
}

// The continuous-action counterpart of Run.
absl::StatusOr<JobOutput> RunContinuous(const ArtifactStore& artifacts, const JobRecord& job,
                                        JobContext& ctx) {
  const v1::EvaluateSpec& spec = job.spec.evaluate();
  absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> policy =
      LoadContinuousPolicy(artifacts, spec.policy());
  if (!policy.ok()) return policy.status();
  const eval::EvalConfig config = ConfigOf(spec);
  v1::JobResult result;
  if (!spec.teacher().empty()) {
    absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> teacher =
        LoadContinuousPolicy(artifacts, spec.teacher());
    if (!teacher.ok()) return teacher.status();
    absl::StatusOr<eval::OnPolicyActionFidelity> f =
        eval::StudentStateActionFidelity(**policy, **teacher, config, &ctx.cancel);
    if (!f.ok()) return f.status();
    v1::EvaluateResult* r = result.mutable_evaluate();
    *r = ToProto(f->student_returns);
    r->set_action_mae(f->fidelity.mean_abs_difference);
    r->set_action_r_squared(f->fidelity.r_squared);
    return JobOutput(std::move(result));
  }
  absl::StatusOr<eval::EvalResult> e = eval::EvaluateContinuous(**policy, config, &ctx.cancel);
  if (!e.ok()) return e.status();
  *result.mutable_evaluate() = ToProto(*e);
  return JobOutput(std::move(result));
}

absl::StatusOr<JobOutput> Run(const ArtifactStore& artifacts, const JobRecord& job,
                              JobContext& ctx) {
  const v1::EvaluateSpec& spec = job.spec.evaluate();
  if (IsContinuousEnv(spec.env_id())) return RunContinuous(artifacts, job, ctx);
  absl::StatusOr<std::unique_ptr<rl::Policy>> policy = LoadPolicy(artifacts, spec.policy());
  if (!policy.ok()) return policy.status();
  const eval::EvalConfig config = ConfigOf(spec);
  v1::JobResult result;
  if (!spec.teacher().empty()) {
    absl::StatusOr<std::unique_ptr<rl::Policy>> teacher = LoadPolicy(artifacts, spec.teacher());
    if (!teacher.ok()) return teacher.status();
    absl::StatusOr<eval::OnPolicyFidelity> f =
        eval::StudentStateAgreement(**policy, **teacher, config, &ctx.cancel);
    if (!f.ok()) return f.status();
    *result.mutable_evaluate() = ToProto(f->student_returns);
    result.mutable_evaluate()->set_fidelity(f->agreement);
    return JobOutput(std::move(result));
  }
  absl::StatusOr<eval::EvalResult> e = eval::Evaluate(**policy, config, &ctx.cancel);
  if (!e.ok()) return e.status();
  *result.mutable_evaluate() = ToProto(*e);
  return JobOutput(std::move(result));
}

}  // namespace

JobKind EvaluateKind(const ArtifactStore* artifacts) {
  return {.name = "evaluate",
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            return Run(*artifacts, job, ctx);
          }};
}

}  // namespace xrl::server::jobs
