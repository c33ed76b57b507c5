#include "server/local_artifact_store.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/job.h"
#include "server/sha256.h"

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
    spdlog::error("artifact of job {}: cannot stat {}: {}", job_id, path, ec.message());
    return absl::InternalError(
        absl::StrCat("artifact of job '", job_id, "' cannot be looked at (see the server log)"));
  }
  return absl::OkStatus();
}

absl::Status Unreadable(const std::string& job_id, const std::string& path) {
  // The file exists, so this is permission or I/O trouble, not a missing artifact. Clients learn
  // the job, the operator the file (a server's paths are not the clients' business).
  spdlog::error("artifact of job {} exists but cannot be read: {}", job_id, path);
  return absl::InternalError(absl::StrCat("artifact of job '", job_id,
                                          "' exists but cannot be read (see the server log)"));
}

std::string DigestPath(const std::string& artifact_path) {
  return artifact_path.substr(0, artifact_path.size() - 5) + ".sha256";  // ".json" -> ".sha256"
}

}  // namespace

absl::Status LocalArtifactStore::CheckDigest(const std::string& job_id,
                                             const std::string& actual) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  const std::string digest_path = DigestPath(*path);
  std::error_code ec;
  if (!std::filesystem::exists(digest_path, ec)) return absl::OkStatus();  // written before digests
  absl::StatusOr<std::string> recorded = util::ReadFile(digest_path);
  if (!recorded.ok()) return Unreadable(job_id, digest_path);
  if (recorded->substr(0, 64) != actual) {
    spdlog::error("artifact of job {} is damaged: {} no longer matches the SHA-256 in {}", job_id,
                  *path, digest_path);
    return absl::DataLossError(absl::StrCat("artifact of job '", job_id,
                                            "' is damaged: its SHA-256 is ", actual.substr(0, 16),
                                            "..., recorded ", recorded->substr(0, 16), "..."));
  }
  return absl::OkStatus();
}

absl::Status LocalArtifactStore::Verify(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  absl::StatusOr<std::string> actual = Sha256HexOfFile(*path);
  if (!actual.ok()) return Unreadable(job_id, *path);
  return CheckDigest(job_id, *actual);
}

absl::StatusOr<std::string> LocalArtifactStore::PathFor(const std::string& job_id) const {
  if (absl::Status s = ValidateJobId(job_id); !s.ok()) return s;
  return absl::StrCat(dir_, "/", job_id, ".json");
}

absl::Status LocalArtifactStore::Write(const std::string& job_id, const std::string& bytes) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  // The digest goes first: a crash between the two leaves a digest without its file (NOT_FOUND
  // as before) or an old file with a new digest (DATA_LOSS), never bytes passed off as intact.
  if (absl::Status s = util::WriteFileAtomically(DigestPath(*path), Sha256Hex(bytes) + "\n");
      !s.ok()) {
    return s;
  }
  absl::Status written = util::WriteFileAtomically(*path, bytes);
  if (!written.ok()) {
    // A job's artifact is written once: a digest without its bytes would only mislead --check.
    std::error_code ec;
    std::filesystem::remove(DigestPath(*path), ec);
  }
  return written;
}

absl::StatusOr<std::string> LocalArtifactStore::ReadBytes(const std::string& job_id) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  absl::StatusOr<std::string> bytes = util::ReadFile(*path);
  if (!bytes.ok()) return Unreadable(job_id, *path);
  if (absl::Status s = CheckDigest(job_id, Sha256Hex(*bytes)); !s.ok()) return s;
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

absl::StatusOr<std::string> LocalArtifactStore::ReadRange(const std::string& job_id, int64_t offset,
                                                          int64_t max_bytes) const {
  absl::StatusOr<std::string> path = PathFor(job_id);
  if (!path.ok()) return path.status();
  if (absl::Status s = CheckExists(job_id, *path); !s.ok()) return s;
  // A download starts at offset 0: the whole file is checked before its first byte is sent.
  if (offset == 0) {
    if (absl::Status s = Verify(job_id); !s.ok()) return s;
  }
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
  for (const std::string& p : {*path, DigestPath(*path)}) {
    std::error_code ec;
    std::filesystem::remove(p, ec);
    if (ec) return absl::InternalError(absl::StrCat("cannot remove ", p, ": ", ec.message()));
  }
  return absl::OkStatus();
}

}  // namespace xrl::server
