// xrlctl datasets upload: upload a CSV dataset as an "upload" job.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "core/util/file_io.h"

namespace xrl::client {

void RegisterDatasetsUpload(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* datasets = app.add_subcommand("datasets", "Datasets");
  datasets->require_subcommand(1);
  CLI::App* upload = datasets->add_subcommand("upload", "Upload a CSV dataset");
  upload->add_option("FILE", args->file, "CSV: obs_0..obs_{k-1},action[,...]")
      ->required()
      ->check(CLI::ExistingFile);
  upload->add_option("--env", args->env_id, "Environment id")->required();
  upload->callback([&global, args] {
    absl::StatusOr<std::string> csv = util::ReadFile(args->file);
    ThrowIfError(csv.status(), "datasets upload");
    absl::StatusOr<v1::Job> job = MakeArtifactClient(global).UploadDataset(args->env_id, *csv);
    ThrowIfError(job.status(), absl::StrCat("datasets upload ", args->file));
    PrintJob(*job, global, std::cout);
  });
}

}  // namespace xrl::client
