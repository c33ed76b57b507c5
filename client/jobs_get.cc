// xrlctl jobs get: one job.
#include <iostream>
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/enum_names.h"
#include "client/job_printer.h"

namespace xrl::client {
namespace {

struct GetArgs {
  std::string id;
  std::string view = "full";
};

}  // namespace

void RegisterJobsGet(CLI::App& jobs, const GlobalOptions& global) {
  auto args = std::make_shared<GetArgs>();
  CLI::App* get = jobs.add_subcommand("get", "Show one job");
  get->add_option("ID", args->id, "Job id")->required();
  get->add_option("--view", args->view,
                  "full (with its result and progress figures) or basic (without)")
      ->check(CLI::IsMember(ViewNames()))
      ->capture_default_str();
  get->callback([&global, args] {
    absl::StatusOr<v1::JobView> view = ParseView(args->view);
    ThrowIfError(view.status(), "jobs get --view");
    absl::StatusOr<v1::Job> job = MakeJobClient(global).Get(args->id, *view);
    ThrowIfError(job.status(), "jobs get");
    PrintJob(*job, global, std::cout);
  });
}

}  // namespace xrl::client
