// The closed set of job kinds as a value: the enum the server compares, and the one table that maps
// it to the names clients, stores and logs use ("train", "collect", ...). A name becomes a
// JobKindId once, where it enters (a store row, a ListJobs filter, an HTTP query); past that edge
// no kind is a string.
#ifndef XRL_SERVER_JOB_KIND_ID_H_
#define XRL_SERVER_JOB_KIND_ID_H_

#include <optional>
#include <ostream>
#include <string>

#include "absl/status/statusor.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server {

// One per JobSpec case, in JobSpec's order.
enum class JobKindId {
  kTrain,     // "train": a PPO teacher
  kCollect,   // "collect": a dataset from a teacher
  kDistill,   // "distill": a student fitted to a dataset
  kEvaluate,  // "evaluate": returns of a teacher or student (no artifact)
  kPipeline,  // "pipeline": the paper's experiment, coordinating the others
  kUpload,    // "upload": a dataset sent by a client (made by the server, never submitted)
  kImport,    // "import": an ONNX teacher sent by a client (likewise)
};

// The name of `kind`, as stores write it and clients read it ("train", ...).
const std::string& JobKindName(JobKindId kind);
// The kind named `name`, or nullopt.
std::optional<JobKindId> FindJobKind(const std::string& name);
// The kind named `name`; INVALID_ARGUMENT "<field>: '<name>' is not one of: train, ..." otherwise.
absl::StatusOr<JobKindId> ParseJobKind(const std::string& field, const std::string& name);
// The kind of the spec's case; nullopt when none is set.
std::optional<JobKindId> JobKindOf(const v1::JobSpec& spec);
// Every name, comma-separated in JobSpec's order, for error messages.
const std::string& JobKindNameList();

// Prints JobKindName (so gtest and logs show "train", not a number).
std::ostream& operator<<(std::ostream& out, JobKindId kind);

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_KIND_ID_H_
