// Artifact files (models, datasets) under the data dir, one per producing job, written atomically.
#ifndef XRL_SERVER_ARTIFACT_STORE_H_
#define XRL_SERVER_ARTIFACT_STORE_H_

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

// Thread-safe (each call touches one file; writes are temp file + fsync + rename).
class ArtifactStore {
 public:
  // `dir` must exist.
  explicit ArtifactStore(std::string dir) : dir_(std::move(dir)) {}

  // dir/<job id>.json. The id is validated first, so a path never leaves the directory.
  absl::StatusOr<std::string> PathFor(const std::string& job_id) const;
  absl::Status Write(const std::string& job_id, const nlohmann::json& artifact) const;
  // The file's bytes. NotFoundError only if the job has no artifact file; INTERNAL when it exists
  // but cannot be read (permissions, I/O).
  absl::StatusOr<std::string> ReadBytes(const std::string& job_id) const;
  // ReadBytes parsed; DataLossError when the file is not valid JSON.
  absl::StatusOr<nlohmann::json> Read(const std::string& job_id) const;
  // OK if there was nothing to remove.
  absl::Status Remove(const std::string& job_id) const;

 private:
  std::string dir_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ARTIFACT_STORE_H_
