// Where job artifacts (teacher models, datasets, students, report bundles) are read from. One
// artifact per producing job, immutable once its job has SUCCEEDED. Artifacts are written only by
// the job store, together with the job's final state (JobStore::Finish / Insert), so a SUCCEEDED
// job always has its artifact and a failed or superseded run never leaves one behind.
#ifndef XRL_SERVER_ARTIFACT_STORE_H_
#define XRL_SERVER_ARTIFACT_STORE_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

// Implementations are thread-safe.
class ArtifactStore {
 public:
  virtual ~ArtifactStore() = default;

  // The artifact's bytes. NotFoundError only if the job has no artifact; INTERNAL when it exists
  // but cannot be read (permissions, I/O), UNAVAILABLE when the store cannot be reached.
  virtual absl::StatusOr<std::string> ReadBytes(const std::string& job_id) const = 0;
  // The artifact's size in bytes; errors as ReadBytes.
  virtual absl::StatusOr<int64_t> Size(const std::string& job_id) const = 0;
  // At most `max_bytes` bytes from `offset` (fewer at the end; empty past it); errors as
  // ReadBytes. Downloads stream with it, so no whole artifact is held for one.
  virtual absl::StatusOr<std::string> ReadRange(const std::string& job_id, int64_t offset,
                                                int64_t max_bytes) const = 0;

  // ReadBytes parsed as JSON; DataLossError when it is not valid JSON.
  absl::StatusOr<nlohmann::json> Read(const std::string& job_id) const;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ARTIFACT_STORE_H_
