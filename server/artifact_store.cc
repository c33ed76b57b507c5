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

absl::StatusOr<std::string> ArtifactStore::ReadBytes(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(*path, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' has no artifact"));
  }
  if (ec) {
    return absl::InternalError(
        absl::StrCat("artifact of job '", job_id, "': cannot stat ", *path, ": ", ec.message()));
  }
  absl::StatusOr<std::string> bytes = util::ReadFile(*path);
  if (!bytes.ok()) {
    // The file exists, so this is permission or I/O trouble, not a missing artifact.
    return absl::InternalError(
        absl::StrCat("artifact of job '", job_id, "' exists but cannot be read: ", *path));
  }
  return bytes;
}

absl::StatusOr<nlohmann::json> ArtifactStore::Read(const std::string& job_id) const {
  absl::StatusOr<std::string> text = ReadBytes(job_id);
  if (!text.ok()) return text.status();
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
