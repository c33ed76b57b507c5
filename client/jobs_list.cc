// xrlctl jobs list: every job (all pages), filtered by the server.
#include <iostream>
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/enum_names.h"
#include "client/job_pages.h"
#include "client/job_printer.h"

namespace xrl::client {
namespace {

struct ListArgs {
  std::string kind;
  std::string state;
  std::string parent;
  std::string view = "basic";
  int32_t page_size = 0;
};

}  // namespace

void RegisterJobsList(CLI::App& jobs, const GlobalOptions& global) {
  auto args = std::make_shared<ListArgs>();
  CLI::App* list = jobs.add_subcommand("list", "List jobs in submission order (every page)");
  // Either case is accepted and turned into the canonical name.
  list->add_option("--kind", args->kind, "Only this kind (any case)")
      ->transform(CLI::IsMember(JobKindNames(), CLI::ignore_case));
  list->add_option("--parent", args->parent, "Only the children of this pipeline job");
  list->add_option("--state", args->state, "Only this state (any case)")
      ->transform(CLI::IsMember(StateNames(), CLI::ignore_case));
  list->add_option("--view", args->view,
                   "basic (no results and progress figures) or full (everything)")
      ->check(CLI::IsMember(ViewNames()))
      ->capture_default_str();
  CLI::Option* page_size =
      list->add_option("--page-size", args->page_size,
                       "Jobs per request, 1..1000 (default: the server's, 100); every page is "
                       "fetched either way")
          ->check(CLI::Range(1, 1000));
  list->callback([&global, args, page_size] {
    v1::ListJobsRequest request;
    request.set_kind(args->kind);
    request.set_parent(args->parent);
    if (!args->state.empty()) {
      absl::StatusOr<v1::JobState> state = ParseState(args->state);
      ThrowIfError(state.status(), "jobs list --state");
      request.set_state(*state);
    }
    absl::StatusOr<v1::JobView> view = ParseView(args->view);
    ThrowIfError(view.status(), "jobs list --view");
    request.set_view(*view);
    if (page_size->count() > 0) request.set_page_size(args->page_size);
    JobClient client = MakeJobClient(global);
    absl::StatusOr<v1::ListJobsResponse> all = ListAllJobs(
        [&client](const v1::ListJobsRequest& page) { return client.List(page); }, request);
    ThrowIfError(all.status(), "jobs list");
    PrintJobList(*all, global, std::cout);
  });
}

}  // namespace xrl::client
