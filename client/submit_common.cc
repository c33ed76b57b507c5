#include "client/submit_common.h"

#include <iostream>
#include <optional>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/connection.h"
#include "client/enum_names.h"
#include "client/flag_terms.h"
#include "client/job_printer.h"

namespace xrl::client {

void SubmitAndReport(const GlobalOptions& global, const v1::JobSpec& spec, const WaitFlags& wait) {
  JobClient client = MakeJobClient(global);
  absl::StatusOr<v1::Job> job = client.Submit(spec);
  ThrowIfError(InFlagTerms(job.status(), spec), "submit");
  if (!wait.wait && !wait.watch) {
    PrintJob(*job, global, std::cout);
    return;
  }
  std::optional<ProgressReporter> progress;
  if (wait.watch) progress.emplace();
  absl::StatusOr<v1::Job> last = client.Watch(job->id(), [&](const v1::Job& update) {
    if (progress.has_value()) progress->Update(update);
  });
  progress.reset();
  ThrowIfError(last.status(), "watch");
  PrintJob(*last, global, std::cout);
  if (last->state() != v1::SUCCEEDED) {
    throw CommandError(kExitFailure,
                       absl::StrCat("job ", last->id(), " ", StateName(last->state()),
                                    last->has_error() ? ": " + last->error().message() : ""));
  }
}

void AddWaitFlags(CLI::App* cmd, WaitFlags* flags) {
  CLI::Option* wait = cmd->add_flag("--wait", flags->wait, "Wait until the job is done");
  CLI::Option* watch = cmd->add_flag(
      "--watch", flags->watch,
      "Follow the job until done: a progress bar on a terminal, else a line at each change of "
      "state and at most one every 5 s between them");
  wait->excludes(watch);
}

}  // namespace xrl::client
