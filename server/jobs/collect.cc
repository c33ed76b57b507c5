// Collect jobs: a behaviour-cloning dataset of a trained teacher's decisions (float actions for a
// continuous-action environment's Gaussian PPO teacher).
#include "core/data/collector.h"
#include "core/data/dataset_io.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"

namespace xrl::server::jobs {
namespace {

data::CollectConfig ConfigOf(const v1::CollectSpec& spec) {
  data::CollectConfig c;
  if (spec.has_steps()) c.steps = spec.steps();
  if (spec.has_seed()) c.seed = spec.seed();
  return c;
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup& lookup) {
  const v1::CollectSpec& in = spec.collect();
  absl::StatusOr<JobRecord> teacher =
      Reference(lookup, "collect.teacher", in.teacher(), kTeacherKinds);
  if (!teacher.ok()) return teacher.status();
  const data::CollectConfig config = ConfigOf(in);
  if (absl::Status s = config.Validate(); !s.ok()) return FieldPath("collect", s);
  ValidatedSpec out;
  v1::CollectSpec* c = out.spec.mutable_collect();
  c->set_teacher(in.teacher());
  c->set_steps(config.steps);
  c->set_seed(config.seed);
  c->set_env_id(TeacherEnvId(*teacher));
  out.refs = {in.teacher()};
  return out;
}

// The teacher's deterministic actions (rl::Box: its clipped mean) over the spec's steps.
template <rl::ActionSpace Space>
absl::StatusOr<JobOutput> RunOn(const ArtifactStore& artifacts, const JobRecord& job,
                                JobContext& ctx) {
  const v1::CollectSpec& spec = job.spec.collect();
  absl::StatusOr<std::unique_ptr<typename Space::Policy>> teacher =
      LoadPolicy<Space>(artifacts, spec.teacher());
  if (!teacher.ok()) return teacher.status();
  absl::StatusOr<eval::DatasetOf<Space>> d =
      data::Collect<Space>(**teacher, ConfigOf(spec), &ctx.cancel);
  if (!d.ok()) return d.status();
  JobOutput out;
  out.artifact = data::DatasetToJson(*d).dump();
  v1::DatasetResult* r = out.result.mutable_collect();
  r->set_dataset(job.id);
  r->set_rows(d->size());
  r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
  if constexpr (!Space::kContinuous) {
    for (int64_t n : d->ClassCounts()) r->add_class_counts(n);
  }
  return out;
}

absl::StatusOr<JobOutput> Run(const ArtifactStore& artifacts, const JobRecord& job,
                              JobContext& ctx) {
  return OnActionSpace(job.spec.collect().env_id(),
                       [&]<typename Space>(Space) { return RunOn<Space>(artifacts, job, ctx); });
}

}  // namespace

JobKind CollectKind(const ArtifactStore* artifacts) {
  return {.id = JobKindId::kCollect,
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            return Run(*artifacts, job, ctx);
          }};
}

}  // namespace xrl::server::jobs
