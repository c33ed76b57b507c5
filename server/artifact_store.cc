#include "server/artifact_store.h"

#include "absl/strings/str_cat.h"

namespace xrl::server {

absl::StatusOr<nlohmann::json> ArtifactStore::Read(const std::string& job_id) const {
  absl::StatusOr<std::string> text = ReadBytes(job_id);
  if (!text.ok()) return text.status();
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return absl::DataLossError(absl::StrCat("artifact of job '", job_id, "' is corrupt"));
  }
  return j;
}

}  // namespace xrl::server
