// Evaluate jobs: a teacher or student over whole episodes; a distilled student's fidelity to its
// teacher on the states it visits (agreement for discrete actions, action distance and R^2 for
// continuous ones).
#include "core/eval/evaluate.h"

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

// A student's fidelity on the states it visits, in the result's fields for the kind.
void SetFidelity(const eval::Fidelity<rl::Discrete>& f, v1::EvaluateResult* r) {
  r->set_fidelity(f.agreement);
}
void SetFidelity(const eval::Fidelity<rl::Box>& f, v1::EvaluateResult* r) {
  r->set_action_mae(f.mean_abs_difference);
  r->set_action_r_squared(f.r_squared);
}

template <rl::ActionSpace Space>
absl::StatusOr<JobOutput> RunOn(const ArtifactStore& artifacts, const JobRecord& job,
                                JobContext& ctx) {
  const v1::EvaluateSpec& spec = job.spec.evaluate();
  absl::StatusOr<std::unique_ptr<typename Space::Policy>> policy =
      LoadPolicy<Space>(artifacts, spec.policy());
  if (!policy.ok()) return policy.status();
  const eval::EvalConfig config = ConfigOf(spec);
  v1::JobResult result;
  if (!spec.teacher().empty()) {
    absl::StatusOr<std::unique_ptr<typename Space::Policy>> teacher =
        LoadPolicy<Space>(artifacts, spec.teacher());
    if (!teacher.ok()) return teacher.status();
    absl::StatusOr<eval::StudentStateResult<Space>> f =
        eval::StudentStateFidelity<Space>(**policy, **teacher, config, &ctx.cancel);
    if (!f.ok()) return f.status();
    *result.mutable_evaluate() = ToProto(f->student_returns);
    SetFidelity(f->fidelity, result.mutable_evaluate());
    return JobOutput(std::move(result));
  }
  absl::StatusOr<eval::EvalResult> e = eval::Evaluate<Space>(**policy, config, &ctx.cancel);
  if (!e.ok()) return e.status();
  *result.mutable_evaluate() = ToProto(*e);
  return JobOutput(std::move(result));
}

absl::StatusOr<JobOutput> Run(const ArtifactStore& artifacts, const JobRecord& job,
                              JobContext& ctx) {
  return OnActionSpace(job.spec.evaluate().env_id(),
                       [&]<typename Space>(Space) { return RunOn<Space>(artifacts, job, ctx); });
}

}  // namespace

JobKind EvaluateKind(const ArtifactStore* artifacts) {
  return {.id = JobKindId::kEvaluate,
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            return Run(*artifacts, job, ctx);
          }};
}

}  // namespace xrl::server::jobs
