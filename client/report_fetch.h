// Fetching a finished pipeline's report: its bundle (the artifact) unpacked into a directory and
// checked against the pipeline's typed result.
#ifndef XRL_CLIENT_REPORT_FETCH_H_
#define XRL_CLIENT_REPORT_FETCH_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/artifact_client.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// Unless `job` (full view) is a SUCCEEDED pipeline with a PipelineResult, FailedPreconditionError
// saying it has no report bundle, before anything is downloaded. Else downloads job.id()'s
// artifact and writes it under `dir` (WriteReportBundle with `overwrite`, whose errors are
// returned as they are);
// returns the files written. DataLossError if they are not the files the result lists (they stay
// written).
absl::StatusOr<std::vector<std::string>> FetchReport(ArtifactClient& artifacts, const v1::Job& job,
                                                     const std::string& dir, bool overwrite);

}  // namespace xrl::client

#endif  // XRL_CLIENT_REPORT_FETCH_H_
