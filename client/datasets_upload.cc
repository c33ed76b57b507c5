// xrlctl datasets upload: upload a CSV dataset as an "upload" job.
#include <fstream>
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"

namespace xrl::client {

void RegisterDatasetsUpload(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* datasets = app.add_subcommand("datasets", "Datasets");
  datasets->require_subcommand(1);
  CLI::App* upload = datasets->add_subcommand(
      "upload",
      "Upload a CSV dataset, streamed from the file: the one size limit is the server's "
      "(xrld --max-upload-bytes, 64 MiB unless set otherwise; a larger file is refused naming it)");
  upload
      ->add_option("FILE", args->file,
                   "CSV headed obs_0..obs_{k-1},action[,...] or with the environment's feature "
                   "names (as `envs list` prints them) in place of obs_i")
      ->required()
      ->check(CLI::ExistingFile);
  upload->add_option("--env", args->env_id, "Environment id")->required();
  upload->callback([&global, args] {
    std::ifstream in(args->file, std::ios::binary);
    if (!in) throw CommandError(kExitFailure, "datasets upload: cannot open " + args->file);
    absl::StatusOr<v1::Job> job =
        MakeArtifactClient(global).UploadDataset(args->env_id, in, args->file);
    ThrowIfError(job.status(), absl::StrCat("datasets upload ", args->file));
    PrintJob(*job, global, std::cout);
  });
}

}  // namespace xrl::client
