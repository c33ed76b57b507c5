// Job records as the manager makes them, for tests of the job stores.
#ifndef XRL_TESTS_SERVER_JOB_RECORDS_H_
#define XRL_TESTS_SERVER_JOB_RECORDS_H_

#include <string>
#include <vector>

#include "server/job.h"
#include "server/job_store.h"

namespace xrl::server {

// A spec of the kind's case (the store keeps it as given).
inline v1::JobSpec SpecOf(const std::string& kind, uint64_t tag) {
  v1::JobSpec spec;
  if (kind == "train") {
    spec.mutable_train()->set_env_id("CartPole-v1");
    spec.mutable_train()->set_seed(tag);
  } else if (kind == "collect") {
    spec.mutable_collect()->set_teacher("j0000000000000001");
    spec.mutable_collect()->set_steps(static_cast<int>(tag));
  } else if (kind == "evaluate") {
    spec.mutable_evaluate()->set_policy("j0000000000000002");
    spec.mutable_evaluate()->set_episodes(static_cast<int>(tag));
  } else if (kind == "pipeline") {
    spec.mutable_pipeline()->add_env_ids("CartPole-v1");
    spec.mutable_pipeline()->set_seed(tag);
  } else {
    spec.mutable_upload()->set_env_id("CartPole-v1");
    spec.mutable_upload()->set_bytes(static_cast<int64_t>(tag));
  }
  return spec;
}

// A new job record as the manager makes one: QUEUED, or finished with a result (SUCCEEDED) or
// an error (FAILED, CANCELLED).
inline JobRecord NewJob(const std::string& kind, v1::JobState state = v1::QUEUED,
                        const std::string& parent = "", uint64_t tag = 7) {
  JobRecord job;
  job.id = NewJobId();
  job.kind = *FindJobKind(kind);
  job.parent = parent;
  job.spec = SpecOf(kind, tag);
  job.state = state;
  job.create_time_ms = NowMs();
  job.version = 1;
  if (state == v1::SUCCEEDED) {
    job.progress = 1.0;
    job.start_time_ms = job.end_time_ms = job.create_time_ms;
    v1::TrainResult* r = job.result.mutable_train();
    r->set_teacher(job.id);
    r->set_timesteps(static_cast<int64_t>(tag) * 100);
    job.metrics.mutable_train()->set_timesteps(static_cast<int64_t>(tag) * 100);
  } else if (state == v1::FAILED || state == v1::CANCELLED) {
    job.error = "it went wrong";
    job.error_code = static_cast<int>(absl::StatusCode::kInternal);
    job.end_time_ms = job.create_time_ms;
  }
  return job;
}

// A SUCCEEDED train job whose result holds `points` curve points (about 20 bytes each).
inline JobRecord BigJob(int points) {
  JobRecord job = NewJob("train", v1::SUCCEEDED);
  for (int i = 0; i < points; ++i) {
    v1::CurvePoint* p = job.result.mutable_train()->add_curve();
    p->set_timesteps(i + 1);
    p->set_mean_return(0.5 + i);
  }
  return job;
}

inline std::vector<std::string> Ids(const JobPage& page) {
  std::vector<std::string> ids;
  for (const JobRecord& j : page.jobs) ids.push_back(j.id);
  return ids;
}

}  // namespace xrl::server

#endif  // XRL_TESTS_SERVER_JOB_RECORDS_H_
