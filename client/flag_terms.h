// Server errors about a spec the CLI built, retold in the CLI's terms: the server names spec
// fields ("distill.tree.max_depth", "pipeline.env_ids") and enum values ("METHOD_TUNE"); a user
// typed flags ("--max-depth", "--env") and names ("--method tune").
#ifndef XRL_CLIENT_FLAG_TERMS_H_
#define XRL_CLIENT_FLAG_TERMS_H_

#include <string>

#include "absl/status/status.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// `message` with every spec field path of `spec`'s kind that a submit verb sets from a flag
// replaced by that flag (longest path first, whole paths only: "pipeline.steps" is not touched
// inside "pipeline.steps_per_x"), "train.config.KEY" by "--config key KEY", and the student,
// method and Q-estimator value names by the flag and the CLI's name ("STUDENT_TREE" ->
// "--student tree"; "--methods tune" for a pipeline). Text it does not know stays as it is.
std::string InFlagTerms(const std::string& message, const v1::JobSpec& spec);
// `status` with InFlagTerms applied to its message (same code); OK stays OK.
absl::Status InFlagTerms(const absl::Status& status, const v1::JobSpec& spec);

}  // namespace xrl::client

#endif  // XRL_CLIENT_FLAG_TERMS_H_
