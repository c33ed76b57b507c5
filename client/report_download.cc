// xrlctl report download: a finished pipeline's report and its results table.
#include <filesystem>
#include <iostream>
#include <memory>

#include "client/agent_table.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "client/report_fetch.h"

namespace xrl::client {
namespace {

struct ReportArgs {
  std::string id;
  std::string out = "xrl-report";
  bool overwrite = false;
};

}  // namespace

void RegisterReportDownload(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* report = app.add_subcommand("report", "Pipeline reports");
  report->require_subcommand(1);
  CLI::App* download = report->add_subcommand(
      "download", "Download a pipeline's report; print its results table (-o json: its result)");
  download->add_option("ID", args->id, "Pipeline job id")->required();
  download
      ->add_option("--out", args->out,
                   "The folder the report is written to (open DIR/index.html); refused if it "
                   "exists and is not empty, unless --overwrite")
      ->capture_default_str();
  download->add_flag("--overwrite", args->overwrite,
                     "Replace an existing report folder --out whole (its earlier files are "
                     "removed)");
  download->callback([&global, args] {
    absl::StatusOr<v1::Job> job = MakeJobClient(global).Get(args->id, v1::JOB_VIEW_FULL);
    ThrowIfError(job.status(), "report download");
    ArtifactClient artifacts = MakeArtifactClient(global);
    absl::StatusOr<std::vector<std::string>> files =
        FetchReport(artifacts, *job, args->out, args->overwrite);
    ThrowIfError(files.status(), "report download");
    const bool json = global.output == "json";
    const v1::PipelineResult& result = job->response().pipeline();
    if (json) {
      PrintMessageJson(result, std::cout);
    } else {
      PrintAgentTable(AgentsOf(result), std::cout);
    }
    (json ? std::cerr : std::cout)
        << "report: " << (std::filesystem::path(args->out) / "index.html").string() << " ("
        << files->size() << " files)\n";
  });
}

}  // namespace xrl::client
