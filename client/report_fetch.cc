#include "client/report_fetch.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "client/enum_names.h"
#include "client/report_bundle.h"

namespace xrl::client {

absl::StatusOr<std::vector<std::string>> FetchReport(ArtifactClient& artifacts, const v1::Job& job,
                                                     const std::string& dir, bool overwrite) {
  if (job.kind() != "pipeline") {
    return absl::FailedPreconditionError(absl::StrCat(
        "job ", job.id(), " is a ", job.kind(), " job, not a pipeline: it has no report bundle"));
  }
  if (job.state() != v1::SUCCEEDED || !job.response().has_pipeline()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "pipeline ", job.id(), " is ", StateName(job.state()), ": it has no report bundle"));
  }
  if (absl::Status s = CheckReportDestination(dir, overwrite); !s.ok()) return s;
  absl::StatusOr<std::string> bytes = artifacts.Download(job.id());
  if (!bytes.ok()) return bytes.status();
  absl::StatusOr<std::vector<std::string>> written = WriteReportBundle(*bytes, dir, overwrite);
  if (!written.ok()) return written.status();
  const v1::PipelineResult& result = job.response().pipeline();
  const std::set<std::string> listed(result.files().begin(), result.files().end());
  const std::set<std::string> got(written->begin(), written->end());
  if (listed != got) {
    return absl::DataLossError(
        absl::StrCat("the report bundle's ", got.size(), " files differ from the ", listed.size(),
                     " the pipeline's result lists (written to ", dir, " all the same)"));
  }
  return written;
}

}  // namespace xrl::client
