// Artifacts as files in one directory (the SQLite mode's store): DIR/<job id>.json, written
// atomically (temporary file, fsync, rename), beside DIR/<job id>.sha256, its SHA-256 digest
// (written first). Every ReadBytes, and every ReadRange from offset 0 (where a download starts),
// checks the file against its digest: DataLossError naming the job on a mismatch, so a truncated
// or altered artifact is never served. Files from before digests (no .sha256) are read unchecked.
#ifndef XRL_SERVER_LOCAL_ARTIFACT_STORE_H_
#define XRL_SERVER_LOCAL_ARTIFACT_STORE_H_

#include <string>

#include "server/artifact_store.h"

namespace xrl::server {

// Thread-safe: each call touches one file.
class LocalArtifactStore final : public ArtifactStore {
 public:
  // `dir` must exist.
  explicit LocalArtifactStore(std::string dir) : dir_(std::move(dir)) {}

  // dir/<job id>.json. The id is validated first, so a path never leaves the directory.
  absl::StatusOr<std::string> PathFor(const std::string& job_id) const;
  // Replaces the artifact of `job_id` atomically (digest first, then the bytes).
  absl::Status Write(const std::string& job_id, const std::string& bytes) const;
  // OK if there was nothing to remove (either file).
  absl::Status Remove(const std::string& job_id) const;
  // OK when the artifact matches its digest (or has none); DataLossError naming the job when
  // not; errors as ReadBytes otherwise. Reads the file in pieces.
  absl::Status Verify(const std::string& job_id) const;

  absl::StatusOr<std::string> ReadBytes(const std::string& job_id) const override;
  absl::StatusOr<int64_t> Size(const std::string& job_id) const override;
  absl::StatusOr<std::string> ReadRange(const std::string& job_id, int64_t offset,
                                        int64_t max_bytes) const override;

 private:
  // Compares `actual` (hex) with the recorded digest of `job_id`, if any.
  absl::Status CheckDigest(const std::string& job_id, const std::string& actual) const;

  std::string dir_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_LOCAL_ARTIFACT_STORE_H_
