// xrlctl jobs list|get|watch|cancel|delete.
#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"

namespace xrl::client {
namespace {

struct JobsArgs {
  std::string id;
  std::string kind;
  std::string state;
  std::string parent;
};

const std::map<std::string, v1::JobState>& States() {
  static const auto* states = new std::map<std::string, v1::JobState>{{"QUEUED", v1::QUEUED},
                                                                      {"RUNNING", v1::RUNNING},
                                                                      {"SUCCEEDED", v1::SUCCEEDED},
                                                                      {"FAILED", v1::FAILED},
                                                                      {"CANCELLED", v1::CANCELLED}};
  return *states;
}

}  // namespace

void RegisterJobs(CLI::App& app, const GlobalOptions& global) {
  CLI::App* jobs = app.add_subcommand("jobs", "Inspect and control jobs");
  jobs->require_subcommand(1);
  auto args = std::make_shared<JobsArgs>();

  CLI::App* list = jobs->add_subcommand("list", "List jobs in submission order");
  list->add_option("--kind", args->kind, "Only this kind")
      ->check(CLI::IsMember({"train", "collect", "distill", "evaluate", "pipeline", "upload"}));
  list->add_option("--parent", args->parent, "Only the children of this pipeline job");
  list->add_option("--state", args->state, "Only this state")
      ->check(CLI::IsMember({"QUEUED", "RUNNING", "SUCCEEDED", "FAILED", "CANCELLED"}));
  list->callback([&global, args] {
    JobClient client = MakeJobClient(global);
    v1::ListJobsRequest request;
    request.set_kind(args->kind);
    request.set_parent(args->parent);
    if (!args->state.empty()) request.set_state(States().at(args->state));
    request.set_page_size(1000);
    std::vector<v1::Job> all;
    while (true) {
      absl::StatusOr<v1::ListJobsResponse> page = client.List(request);
      ThrowIfError(page.status(), "jobs list");
      all.insert(all.end(), page->jobs().begin(), page->jobs().end());
      if (page->next_page_token().empty()) break;
      request.set_page_token(page->next_page_token());
    }
    PrintJobs(all, global, std::cout);
  });

  CLI::App* get = jobs->add_subcommand("get", "Show one job");
  get->add_option("ID", args->id, "Job id")->required();
  get->callback([&global, args] {
    absl::StatusOr<v1::Job> job = MakeJobClient(global).Get(args->id);
    ThrowIfError(job.status(), "jobs get");
    PrintJob(*job, global, std::cout);
  });

  CLI::App* watch = jobs->add_subcommand("watch", "Follow a job until it is done");
  watch->add_option("ID", args->id, "Job id")->required();
  watch->callback([&global, args] {
    std::optional<ProgressReporter> progress(std::in_place);
    absl::StatusOr<v1::Job> last = MakeJobClient(global).Watch(
        args->id, [&](const v1::Job& update) { progress->Update(update); });
    progress.reset();
    ThrowIfError(last.status(), "jobs watch");
    PrintJob(*last, global, std::cout);
    if (last->state() != v1::SUCCEEDED) {
      throw CommandError(kExitFailure,
                         absl::StrCat("job ", last->id(), " ", StateName(last->state())));
    }
  });

  CLI::App* cancel = jobs->add_subcommand("cancel", "Cancel a queued or running job");
  cancel->add_option("ID", args->id, "Job id")->required();
  cancel->callback([&global, args] {
    absl::StatusOr<v1::Job> job = MakeJobClient(global).Cancel(args->id);
    ThrowIfError(job.status(), "jobs cancel");
    PrintJob(*job, global, std::cout);
  });

  CLI::App* del = jobs->add_subcommand("delete", "Delete a finished job and its artifact");
  del->add_option("ID", args->id, "Job id")->required();
  del->callback([&global, args] {
    ThrowIfError(MakeJobClient(global).Delete(args->id), "jobs delete");
    if (global.output == "json") {
      std::cout << nlohmann::json{{"deleted", args->id}}.dump() << "\n";
    } else {
      std::cout << "deleted " << args->id << "\n";
    }
  });
}

}  // namespace xrl::client
