#include "server/local_artifact_store.h"

#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/job.h"

namespace xrl::server {
namespace {

// NOT_FOUND when `path` does not exist, INTERNAL when it cannot be looked at.
absl::Status CheckExists(const std::string& job_id, const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' has no artifact"));
  }
  if (ec) {
    return absl::InternalError(
        absl::StrCat("artifact of job '", job_id, "': cannot stat ", path, ": ", ec.message()));
  }
  return absl::OkStatus();
}

absl::Status Unreadable(const std::string& job_id, const std::string& path) {
  // The file exists, so this is permission or I/O trouble, not a missing artifact.
  return absl::InternalError(
      absl::StrCat("artifact of job '", job_id, "' exists but cannot be read: ", path));
}

}  // namespace

absl::StatusOr<std::string> LocalArtifactStore::PathFor(const std::string& job_id) const {
  if (absl::Status s = ValidateJobId(job_id); !s.ok()) return s;
  return absl::StrCat(dir_, "/", job_id, ".json");
}

absl::Status LocalArtifactStore::Write(const std::string& job_id, const std::string& bytes) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  return util::WriteFileAtomically(*path, bytes);
}

absl::StatusOr<std::string> LocalArtifactStore::ReadBytes(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  absl::StatusOr<std::string> bytes = util::ReadFile(*path);
  if (!bytes.ok()) return Unreadable(job_id, *path);
  return bytes;
}

absl::StatusOr<int64_t> LocalArtifactStore::Size(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(*path, ec);
  if (ec) return Unreadable(job_id, *path);
  return static_cast<int64_t>(size);
}

absl::StatusOr<std::string> LocalArtifactStore::ReadRange(const std::string& job_id,
                                                          int64_t offset,
                                                          int64_t max_bytes) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  std::ifstream in(*path, std::ios::binary);
  if (!in) return Unreadable(job_id, *path);
  in.seekg(offset);
  std::string out(static_cast<size_t>(std::max<int64_t>(max_bytes, 0)), '\0');
  in.read(out.data(), static_cast<std::streamsize>(out.size()));
  if (in.bad()) return Unreadable(job_id, *path);
  out.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return out;
}

absl::Status LocalArtifactStore::Remove(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  std::error_code ec;
  std::filesystem::remove(*path, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot remove ", *path, ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace xrl::server
