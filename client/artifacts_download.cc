// xrlctl artifacts download: a job's artifact file.
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"

namespace xrl::client {

void RegisterArtifactsDownload(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* artifacts = app.add_subcommand("artifacts", "Job artifacts");
  artifacts->require_subcommand(1);
  CLI::App* download = artifacts->add_subcommand("download", "Download a job's artifact (JSON)");
  download->add_option("ID", args->id, "Job id")->required();
  download->add_option("--out", args->out, "Destination file")->required();
  download->callback([&global, args] {
    absl::StatusOr<std::string> bytes = MakeArtifactClient(global).Download(args->id);
    ThrowIfError(bytes.status(), "artifacts download");
    Emit(*bytes, args->out);
  });
}

}  // namespace xrl::client
