// Job specs as SubmitJob receives them (protobuf bytes from any client), through the registry's
// validation, with a lookup that knows one succeeded job of each kind and one still running.
// A spec that validates must validate again unchanged: defaults are filled once and for all.
#include <google/protobuf/util/message_differencer.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

#include "server/job.h"
#include "server/jobs/job_kinds.h"

namespace {

namespace server = xrl::server;
namespace v1 = xrl::v1;

void Check(bool ok) {
  if (!ok) std::abort();
}

std::map<std::string, server::JobRecord> KnownJobs() {
  std::map<std::string, server::JobRecord> jobs;
  auto add = [&jobs](const std::string& id, const std::string& kind, v1::JobState state) {
    server::JobRecord r;
    r.id = id;
    r.kind = *server::FindJobKind(kind);
    r.state = state;
    if (kind == "train") r.spec.mutable_train()->set_env_id("CartPole-v1");
    if (kind == "collect") r.spec.mutable_collect()->set_env_id("CartPole-v1");
    if (kind == "upload") r.spec.mutable_upload()->set_env_id("Acrobot-v1");
    if (kind == "distill") r.spec.mutable_distill()->set_env_id("CartPole-v1");
    jobs[id] = r;
  };
  add("j0000000000000001", "train", v1::SUCCEEDED);
  add("j0000000000000002", "collect", v1::SUCCEEDED);
  add("j0000000000000003", "distill", v1::SUCCEEDED);
  add("j0000000000000004", "upload", v1::SUCCEEDED);
  add("j0000000000000005", "train", v1::RUNNING);
  return jobs;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::map<std::string, server::JobRecord> jobs = KnownJobs();
  static const server::JobKindRegistry* registry = [] {
    auto* r = new server::JobKindRegistry();
    r->Add(server::jobs::TrainKind());
    r->Add(server::jobs::CollectKind(nullptr));
    r->Add(server::jobs::DistillKind(nullptr));
    r->Add(server::jobs::EvaluateKind(nullptr));
    r->Add(server::jobs::PipelineKind(nullptr, nullptr, {}));
    return r;
  }();
  const server::JobLookup lookup = [](const std::string& id) -> absl::StatusOr<server::JobRecord> {
    auto it = jobs.find(id);
    if (it == jobs.end()) return absl::NotFoundError("job " + id + " not found");
    return it->second;
  };

  v1::JobSpec spec;
  if (!spec.ParseFromArray(data, static_cast<int>(size))) return 0;
  const server::JobKind* kind = nullptr;
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain:
      kind = registry->Find(server::JobKindId::kTrain);
      break;
    case v1::JobSpec::kCollect:
      kind = registry->Find(server::JobKindId::kCollect);
      break;
    case v1::JobSpec::kDistill:
      kind = registry->Find(server::JobKindId::kDistill);
      break;
    case v1::JobSpec::kEvaluate:
      kind = registry->Find(server::JobKindId::kEvaluate);
      break;
    case v1::JobSpec::kPipeline:
      kind = registry->Find(server::JobKindId::kPipeline);
      break;
    default:
      return 0;
  }
  absl::StatusOr<server::ValidatedSpec> once = kind->validate(spec, lookup);
  if (!once.ok()) {
    Check(!once.status().message().empty() && once.status().message().size() < 4096);
    return 0;
  }
  absl::StatusOr<server::ValidatedSpec> twice = kind->validate(once->spec, lookup);
  Check(twice.ok());
  Check(google::protobuf::util::MessageDifferencer::Equals(once->spec, twice->spec));
  Check(once->refs == twice->refs);
  return 0;
}
