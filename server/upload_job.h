// What an upload becomes once its bytes are in, below the RPC layer: the spec and output of the
// finished job a dataset upload (CSV) or a teacher import (ONNX) is stored as. One shape for both
// RPCs and both action spaces; no gRPC.
#ifndef XRL_SERVER_UPLOAD_JOB_H_
#define XRL_SERVER_UPLOAD_JOB_H_

#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "server/admission.h"
#include "server/job_kind.h"
#include "xrl/v1/artifacts.pb.h"

namespace xrl::server {

// A job the server makes finished (JobManager::AddFinished): its spec, and its output given the
// id it is stored under (a dataset's result names its own id).
struct UploadJob {
  v1::JobSpec spec;
  std::function<absl::StatusOr<JobOutput>(const std::string& id)> output;
};

// OK for a registered environment; INVALID_ARGUMENT naming env_id (and listing the known ids)
// otherwise. Checked at an upload's first chunk, before anything is buffered.
absl::Status CheckUploadEnvId(const std::string& env_id);

// The "upload" job of `csv` for `env_id`: integer actions for a discrete-action environment,
// floats for a continuous one (core/data/dataset_io.h's parsers; INVALID_ARGUMENT naming the
// line otherwise), at most limits.max_dataset_rows rows (RESOURCE_EXHAUSTED naming "data").
absl::StatusOr<UploadJob> DatasetUploadJob(const std::string& env_id, const std::string& csv,
                                           const AdmissionLimits& limits);

// The "import" job of the ONNX model `bytes`, read as `first` (the stream's first chunk, its data
// cleared) describes: env_id, output, output_kind, obs_norm. INVALID_ARGUMENT naming what does not
// fit.
absl::StatusOr<UploadJob> TeacherImportJob(const v1::ImportTeacherChunk& first,
                                           const std::string& bytes);

}  // namespace xrl::server

#endif  // XRL_SERVER_UPLOAD_JOB_H_
