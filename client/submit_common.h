// What the `submit <kind>` verbs share: their flag storage, --wait/--watch and the reporting of
// the submitted job.
#ifndef XRL_CLIENT_SUBMIT_COMMON_H_
#define XRL_CLIENT_SUBMIT_COMMON_H_

#include <CLI/CLI.hpp>
#include <string>

#include "client/global_options.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

struct SubmitArgs {
  v1::SubmitJobRequest request;
  std::string config_file;
  bool wait = false;
  bool watch = false;
  // Flag storage (protobuf fields cannot be bound directly).
  std::string env_id, reference, student;
  uint64_t seed = 0;
  int64_t timesteps = 0;
  int count = 0;
  int max_depth = 0;
};

// Submits args.request, then waits or watches as asked and prints the job. A job that did not
// succeed is a failure (CommandError, exit 1) when waited for.
void SubmitAndReport(const GlobalOptions& global, const SubmitArgs& args);

// Adds the mutually exclusive --wait and --watch flags.
void AddWaitFlags(CLI::App* cmd, SubmitArgs* args);

}  // namespace xrl::client

#endif  // XRL_CLIENT_SUBMIT_COMMON_H_
