// What the `submit <kind>` verbs share: --wait/--watch and the reporting of the submitted job.
#ifndef XRL_CLIENT_SUBMIT_COMMON_H_
#define XRL_CLIENT_SUBMIT_COMMON_H_

#include <CLI/CLI.hpp>

#include "client/global_options.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

struct WaitFlags {
  bool wait = false;
  bool watch = false;
};

// Adds the mutually exclusive --wait and --watch flags, stored in `*flags` (which must outlive
// parsing).
void AddWaitFlags(CLI::App* cmd, WaitFlags* flags);

// Submits `spec`, then waits or watches as asked and prints the job (PrintJob). A waited-for job
// that did not succeed is a failure (CommandError, exit 1) naming its state and error.
void SubmitAndReport(const GlobalOptions& global, const v1::JobSpec& spec, const WaitFlags& wait);

}  // namespace xrl::client

#endif  // XRL_CLIENT_SUBMIT_COMMON_H_
