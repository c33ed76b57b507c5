// The pipeline job: the paper's whole experiment for one or more environments, run as child jobs
// (train -> collect -> distill trees and a logistic regression -> evaluate everything), then the
// report, stored as the pipeline's artifact.
//
// Spec: {"env_ids": [..] (required, distinct registered ids), "seed" (0, the teachers'),
//        "timesteps" (0 = each preset's), "steps" (10000, dataset size), "episodes" (100),
//        "depths" ([1, 2, 3, 4], tree max depths, 1..20), "methods" (["bc"]; any of "bc",
//        "dagger", "viper": every depth is distilled by each), "logreg" (true: a logistic
//        regression by bc, and by dagger when listed), "command" ("", shown in the report)}.
// Student agents are named "tree-d<k>" and "logreg" (bc), "dagger-tree-d<k>", "dagger-logreg",
// "viper-tree-d<k>".
// Metrics while running: {"children": [{"id", "role", "kind", "state"}], "rows": [one per agent
// whose evaluation finished, as report::AgentResult JSON plus "env_id"]}.
// Result: {"report" (this job's id: the artifact is the report bundle), "files" [paths],
//          "results" (results.json without the tree rules and logistic-regression models),
//          "wall_seconds", "children"}.
// Artifact: {"format": "xrl.report_bundle", "version": 1, "files": [{"path", "base64"}]}.
//
// Children are tagged with the pipeline as parent. A pipeline that runs again after a restart
// reuses the children it already submitted (same kind and spec) instead of starting over; one
// failed child fails the pipeline and cancels the rest; cancelling the pipeline cancels them.
#ifndef XRL_SERVER_PIPELINE_RUNNER_H_
#define XRL_SERVER_PIPELINE_RUNNER_H_

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "core/report/report_builder.h"
#include "server/artifact_store.h"
#include "server/job_manager.h"

namespace xrl::server {

// Checks a pipeline spec and fills in its defaults; INVALID_ARGUMENT names the field and range.
absl::StatusOr<nlohmann::json> NormalizePipelineSpec(const nlohmann::json& spec);

// The runner; `jobs` and `artifacts` must outlive it. Register with jobs->AddRunner("pipeline").
JobRunner MakePipelineRunner(JobManager* jobs, const ArtifactStore* artifacts,
                             report::ReportOptions report_options = {});

}  // namespace xrl::server

#endif  // XRL_SERVER_PIPELINE_RUNNER_H_
