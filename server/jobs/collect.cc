// Collect jobs: a behaviour-cloning dataset of a trained teacher's decisions (float actions for a
// continuous-action environment's Gaussian PPO teacher).
#include "core/data/collector.h"
#include "core/data/continuous_collector.h"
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

// The continuous-action counterpart of Run: the teacher's deterministic (clipped) actions.
absl::StatusOr<JobOutput> RunContinuous(const ArtifactStore& artifacts, const JobRecord& job,
                                        JobContext& ctx) {
  const v1::CollectSpec& spec = job.spec.collect();
  absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> teacher =
      LoadContinuousPolicy(artifacts, spec.teacher());
  if (!teacher.ok()) return teacher.status();
  absl::StatusOr<data::ContinuousDataset> d =
      data::CollectContinuous(**teacher, ConfigOf(spec), &ctx.cancel);
  if (!d.ok()) return d.status();
  JobOutput out;
  out.artifact = data::ContinuousDatasetToJson(*d).dump();
  v1::DatasetResult* r = out.result.mutable_collect();
  r->set_dataset(job.id);
  r->set_rows(d->size());
  r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
  return out;
}

absl::StatusOr<JobOutput> Run(const ArtifactStore& artifacts, const JobRecord& job,
                              JobContext& ctx) {
  const v1::CollectSpec& spec = job.spec.collect();
  if (IsContinuousEnv(spec.env_id())) return RunContinuous(artifacts, job, ctx);
  absl::StatusOr<std::unique_ptr<rl::Policy>> teacher = LoadPolicy(artifacts, spec.teacher());
  if (!teacher.ok()) return teacher.status();
  absl::StatusOr<data::Dataset> d = data::Collect(**teacher, ConfigOf(spec), &ctx.cancel);
  if (!d.ok()) return d.status();
  JobOutput out;
  out.artifact = data::DatasetToJson(*d).dump();
  v1::DatasetResult* r = out.result.mutable_collect();
  r->set_dataset(job.id);
  r->set_rows(d->size());
  r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
  for (int64_t n : d->ClassCounts()) r->add_class_counts(n);
  return out;
}

}  // namespace

JobKind CollectKind(const ArtifactStore* artifacts) {
  return {.name = "collect",
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            return Run(*artifacts, job, ctx);
          }};
}

}  // namespace xrl::server::jobs
