// xrlctl datasets upload: upload a CSV dataset as an "upload" job.
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/bounded_read.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"

namespace xrl::client {
namespace {

// The server's upload limit (ArtifactService.UploadDataset).
constexpr size_t kMaxUploadBytes = size_t{256} << 20;

}  // namespace

void RegisterDatasetsUpload(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* datasets = app.add_subcommand("datasets", "Datasets");
  datasets->require_subcommand(1);
  CLI::App* upload = datasets->add_subcommand("upload", "Upload a CSV dataset (at most 256 MiB)");
  upload->add_option("FILE", args->file, "CSV: obs_0..obs_{k-1},action[,...]")
      ->required()
      ->check(CLI::ExistingFile);
  upload->add_option("--env", args->env_id, "Environment id")->required();
  upload->callback([&global, args] {
    absl::StatusOr<std::string> csv = ReadFileAtMost(args->file, kMaxUploadBytes);
    ThrowIfError(csv.status(), "datasets upload");
    absl::StatusOr<v1::Job> job = MakeArtifactClient(global).UploadDataset(args->env_id, *csv);
    ThrowIfError(job.status(), absl::StrCat("datasets upload ", args->file));
    PrintJob(*job, global, std::cout);
  });
}

}  // namespace xrl::client
