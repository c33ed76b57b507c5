#include "server/artifact_store.h"

#include "absl/strings/str_cat.h"
#include "core/util/json_parse.h"

namespace xrl::server {

absl::StatusOr<nlohmann::json> ArtifactStore::Read(const std::string& job_id) const {
  absl::StatusOr<std::string> text = ReadBytes(job_id);
  if (!text.ok()) return text.status();
  absl::StatusOr<nlohmann::json> j =
      util::ParseJson(*text, absl::StrCat("artifact of job '", job_id, "'"));
  if (!j.ok()) {
    // The server wrote it: text that does not parse back is damage, not a caller's mistake.
    return absl::DataLossError(absl::StrCat(j.status().message(), " (the artifact is corrupt)"));
  }
  return j;
}

}  // namespace xrl::server
