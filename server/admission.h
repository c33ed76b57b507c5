// Admission control: what one job may cost, decided from its validated spec before it is stored.
// A spec beyond a limit is refused with RESOURCE_EXHAUSTED naming the field, its estimate, the
// limit and the xrld flag that sets it, so work far beyond the machine never starts.
#ifndef XRL_SERVER_ADMISSION_H_
#define XRL_SERVER_ADMISSION_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server {

// Defaults fit a laptop: the paper's pipeline (at most 1M training steps per environment, 10,000
// dataset rows, 100 evaluation episodes) is far inside every one.
struct AdmissionLimits {
  // Environment steps one job may take: training timesteps, collection steps, DAgger rollouts,
  // evaluation episodes times the environment's time limit (--max-job-steps).
  int64_t max_job_steps = 100'000'000;
  // Rows of a dataset a job makes or aggregates, or an upload holds (--max-dataset-rows).
  int64_t max_dataset_rows = 2'000'000;
  // Estimated memory of one training job (EstimateTrainCost: its rollout, a minibatch's
  // activations and the networks with their optimiser state), bytes (--max-rollout-bytes).
  int64_t max_rollout_bytes = int64_t{2} << 30;
  // Estimated floating-point operations of one training job (EstimateTrainCost), the bound on
  // its compute (--max-train-flops): 1e15, a day or so on a laptop core, 1,000 times the paper's
  // largest preset (Acrobot-v1, about 6e11) and 2.5e14 for hidden [1024, 1024, 1024] over 1M
  // steps of 10 epochs.
  int64_t max_train_flops = 1'000'000'000'000'000;
  // Bytes of one upload (a dataset CSV, a teacher model) as received (--max-upload-bytes): 64 MiB,
  // about a million rows of CSV; a parsed dataset takes a few times its CSV in memory.
  int64_t max_upload_bytes = int64_t{64} << 20;
  // Bytes of one job's stored artifact (--max-artifact-bytes): 512 MiB holds the JSON of
  // --max-dataset-rows rows of every environment.
  int64_t max_artifact_bytes = int64_t{512} << 20;

  // Each limit >= 1; INVALID_ARGUMENT naming the flag otherwise.
  absl::Status Validate() const;
};

// What a training job costs by estimate, from its validated spec.
struct TrainCost {
  int64_t memory_bytes = 0;  // rollout buffers + GAE + a minibatch's activations + networks
  int64_t flops = 0;         // rollouts' forward passes + every epoch's forward and backward
};
TrainCost EstimateTrainCost(const v1::TrainSpec& spec);

// Upper bounds on the bytes of the artifacts a job will store, so --max-artifact-bytes refuses it
// before the work: a dataset of `rows` rows collected on env_id (its JSON), and the teacher a
// train job saves (its networks' JSON). 0 for an unknown environment (validation names it).
int64_t DatasetArtifactBound(int64_t rows, const std::string& env_id);
int64_t TeacherArtifactBound(const v1::TrainSpec& spec);

// OK, or RESOURCE_EXHAUSTED as above. `spec` has every default filled in (JobKind::validate's
// output). A train job asking for fewer timesteps than one rollout is INVALID_ARGUMENT (it would
// train a whole rollout anyway).
absl::Status Admit(const v1::JobSpec& spec, const AdmissionLimits& limits);

// OK while `received` bytes of an upload are within max_upload_bytes; RESOURCE_EXHAUSTED naming
// `field`, the limit and --max-upload-bytes otherwise. Called as chunks arrive, before a chunk is
// kept.
absl::Status AdmitUploadBytes(const std::string& field, int64_t received,
                              const AdmissionLimits& limits);
// OK while an upload's `rows` data rows so far are within max_dataset_rows; RESOURCE_EXHAUSTED
// naming `field`, the limit and --max-dataset-rows otherwise. Called as chunks arrive (with
// CsvRowCounter's count), and once more with the parsed dataset's size.
absl::Status AdmitUploadRows(const std::string& field, int64_t rows, const AdmissionLimits& limits);
// OK when an artifact of `bytes` fits max_artifact_bytes; RESOURCE_EXHAUSTED naming the size, the
// limit and --max-artifact-bytes otherwise (the job then fails and nothing is stored). Train,
// collect and pipeline specs are also checked by Admit against the bounds above, before they run.
absl::Status AdmitArtifactBytes(int64_t bytes, const AdmissionLimits& limits);

}  // namespace xrl::server

#endif  // XRL_SERVER_ADMISSION_H_
