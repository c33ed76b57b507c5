// xrlctl jobs watch: follow a job until it is done.
#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/enum_names.h"
#include "client/job_printer.h"

namespace xrl::client {

void RegisterJobsWatch(CLI::App& jobs, const GlobalOptions& global) {
  auto id = std::make_shared<std::string>();
  CLI::App* watch =
      jobs.add_subcommand("watch", "Follow a job until it is done (exit 1 unless it SUCCEEDED)");
  watch->add_option("ID", *id, "Job id")->required();
  watch->callback([&global, id] {
    std::optional<ProgressReporter> progress(std::in_place);
    absl::StatusOr<v1::Job> last =
        MakeJobClient(global).Watch(*id, [&](const v1::Job& update) { progress->Update(update); });
    progress.reset();
    ThrowIfError(last.status(), "jobs watch");
    PrintJob(*last, global, std::cout);
    if (last->state() != v1::SUCCEEDED) {
      throw CommandError(kExitFailure,
                         absl::StrCat("job ", last->id(), " ", StateName(last->state())));
    }
  });
}

}  // namespace xrl::client
