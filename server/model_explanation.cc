#include "server/model_explanation.h"

#include <memory>

#include "absl/strings/str_cat.h"
#include "core/explain/counterfactual.h"
#include "core/explain/decision_explanation.h"
#include "core/explain/regions.h"
#include "core/students/tree.h"
#include "server/jobs/common.h"
#include "server/proto_convert.h"

namespace xrl::server {
namespace {

// Continuous actions: the action value and the path or contributions; no counterfactuals.
absl::StatusOr<v1::Explanation> ExplainContinuous(const JobRecord& job,
                                                  const std::vector<float>& obs,
                                                  const ArtifactStore& artifacts) {
  absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> policy =
      jobs::LoadPolicy<rl::Box>(artifacts, job.id);
  if (!policy.ok()) return policy.status();
  absl::StatusOr<explain::ContinuousDecisionExplanation> explanation =
      explain::ExplainDecision(**policy, obs);
  if (!explanation.ok()) return jobs::Prefixed("observation", explanation.status());
  return ToProto(*explanation);
}

// Discrete actions: the action and its path or contributions; students add counterfactuals
// scaled by the training data's spread (recorded by the distill job, so no dataset is read per
// call).
absl::StatusOr<v1::Explanation> ExplainDiscrete(const JobRecord& job, const std::vector<float>& obs,
                                                const ArtifactStore& artifacts) {
  absl::StatusOr<std::unique_ptr<rl::Policy>> policy = jobs::LoadPolicy(artifacts, job.id);
  if (!policy.ok()) return policy.status();
  absl::StatusOr<explain::DecisionExplanation> explanation =
      explain::ExplainDecision(**policy, obs);
  if (!explanation.ok()) return jobs::Prefixed("observation", explanation.status());
  v1::Explanation out = ToProto(*explanation);
  if (job.kind != JobKindId::kDistill) return out;
  // Counterfactuals are not built for oblique trees yet: their explanation is the path, each
  // oblique test with its terms.
  if (job.spec.distill().student() == v1::STUDENT_OBLIQUE) return out;
  const auto& stds = job.result.distill().feature_std();
  const std::vector<double> feature_std(stds.begin(), stds.end());
  absl::StatusOr<explain::Counterfactuals> c =
      explain::FindCounterfactuals(**policy, obs, feature_std);
  if (!c.ok()) return jobs::Prefixed("observation", c.status());
  AddCounterfactuals(*c, &out);
  return out;
}

}  // namespace

absl::StatusOr<v1::Explanation> ExplainJobDecision(const std::string& id,
                                                   const std::vector<float>& observation,
                                                   const JobLookup& lookup,
                                                   const ArtifactStore& artifacts) {
  absl::StatusOr<JobRecord> job = jobs::Reference(lookup, "id", id, {"train", "import", "distill"});
  if (!job.ok()) return job.status();
  const std::string env_id =
      job->kind == JobKindId::kDistill ? job->spec.distill().env_id() : jobs::TeacherEnvId(*job);
  if (jobs::IsContinuousEnv(env_id)) return ExplainContinuous(*job, observation, artifacts);
  return ExplainDiscrete(*job, observation, artifacts);
}

absl::StatusOr<v1::QueryRegionsResponse> QueryJobRegions(const std::string& id,
                                                         const std::string& where,
                                                         std::optional<int> action,
                                                         const JobLookup& lookup,
                                                         const ArtifactStore& artifacts) {
  absl::StatusOr<JobRecord> job = jobs::Reference(lookup, "id", id, {"distill"});
  if (!job.ok()) return job.status();
  const v1::DistillSpec& spec = job->spec.distill();
  if (spec.student() == v1::STUDENT_OBLIQUE) {
    return absl::FailedPreconditionError(absl::StrCat(
        "id: job ", id,
        " distilled an oblique tree; regions (leaves as intersections of "
        "half-spaces) are not built for oblique trees yet, only for axis-aligned ones"));
  }
  if (spec.student() != v1::STUDENT_TREE) {
    return absl::FailedPreconditionError(absl::StrCat("id: job ", id, " distilled a ",
                                                      StudentName(spec.student()),
                                                      " student; regions are a tree's leaves"));
  }
  if (jobs::IsContinuousEnv(spec.env_id())) {
    return absl::FailedPreconditionError(
        absl::StrCat("id: job ", id, " distilled a regression tree (", spec.env_id(),
                     " has continuous actions); regions are a classification tree's leaves"));
  }
  absl::StatusOr<explain::Box> box = explain::ParseRegionQuery(spec.env_id(), where);
  if (!box.ok()) return jobs::Prefixed("where", box.status());
  absl::StatusOr<nlohmann::json> artifact = artifacts.Read(id);
  if (!artifact.ok()) return artifact.status();
  absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return absl::DataLossError(
        absl::StrCat("artifact of job ", id, " is not a valid tree: ", tree.status().message()));
  }
  // The teacher's visited states: the dataset the tree was distilled from.
  absl::StatusOr<data::Dataset> dataset = jobs::LoadDataset(artifacts, spec.dataset());
  if (!dataset.ok()) return dataset.status();
  absl::StatusOr<std::vector<explain::Region>> regions =
      explain::QueryRegions(*tree, *box, &*dataset);
  if (!regions.ok()) return jobs::Prefixed("where", regions.status());
  v1::QueryRegionsResponse out;
  for (double v : box->lower) out.add_query_lower(v);
  for (double v : box->upper) out.add_query_upper(v);
  for (const explain::Region& r : *regions) *out.add_regions() = ToProto(r);
  if (action.has_value()) {
    absl::StatusOr<std::optional<std::vector<float>>> witness =
        explain::FindActionWitness(*tree, *box, *action);
    if (!witness.ok()) return jobs::Prefixed("action", witness.status());
    out.set_chooses_action(witness->has_value());
    if (witness->has_value()) {
      for (float v : **witness) out.add_witness(v);
    }
  }
  return out;
}

}  // namespace xrl::server
