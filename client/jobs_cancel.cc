// xrlctl jobs cancel: ask a queued or running job to stop.
#include <iostream>
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"

namespace xrl::client {

void RegisterJobsCancel(CLI::App& jobs, const GlobalOptions& global) {
  auto id = std::make_shared<std::string>();
  CLI::App* cancel = jobs.add_subcommand("cancel", "Cancel a queued or running job");
  cancel->add_option("ID", *id, "Job id")->required();
  cancel->callback([&global, id] {
    absl::StatusOr<v1::Job> job = MakeJobClient(global).Cancel(*id);
    ThrowIfError(job.status(), "jobs cancel");
    PrintJob(*job, global, std::cout);
  });
}

}  // namespace xrl::client
