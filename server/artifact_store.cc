#include "server/artifact_store.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/job.h"

namespace xrl::server {

absl::StatusOr<std::string> ArtifactStore::PathFor(const std::string& job_id) const {
  if (absl::Status s = ValidateJobId(job_id); !s.ok()) return s;
  return absl::StrCat(dir_, "/", job_id, ".json");
}

absl::Status ArtifactStore::Write(const std::string& job_id, const nlohmann::json& artifact) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  return util::WriteFileAtomically(*path, artifact.dump());
}

absl::StatusOr<nlohmann::json> ArtifactStore::Read(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  absl::StatusOr<std::string> text = util::ReadFile(*path);
  if (!text.ok()) return absl::NotFoundError(absl::StrCat("job '", job_id, "' has no artifact"));
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return absl::DataLossError(absl::StrCat("artifact of job '", job_id, "' is corrupt"));
  }
  return j;
}

absl::Status ArtifactStore::Remove(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  std::error_code ec;
  std::filesystem::remove(*path, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot remove ", *path, ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace xrl::server
