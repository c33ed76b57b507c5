// xrlctl: command-line client of xrld. Exit codes: 0 ok, 1 failure, 2 usage.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/global_options.h"
#include "core/util/secret_file.h"

int main(int argc, char** argv) {
  using xrl::client::CommandError;
  xrl::client::GlobalOptions global;
  CLI::App app{"xrlctl: drive the xrl explainable-RL server"};
  app.require_subcommand(1);
  app.add_option("--server", global.server, "xrld address HOST:PORT")
      ->envname("XRL_SERVER")
      ->capture_default_str();
  app.add_option("-o,--output", global.output, "Output format: table or json")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  app.add_option("--token-file", global.token_file, "File with xrld's bearer token")
      ->envname("XRL_TOKEN_FILE")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-ca", global.tls_ca, "PEM root certificates: connect with TLS")
      ->envname("XRL_TLS_CA")
      ->check(CLI::ExistingFile);
  // Read once, before any verb runs.
  app.parse_complete_callback([&global] {
    if (global.token_file.empty()) return;
    // The same reading as xrld's --auth-token-file, so one file is one token on both sides.
    absl::StatusOr<xrl::util::SecretFile> file =
        xrl::util::ReadSecretFile(global.token_file, "--token-file");
    if (!file.ok())
      throw CommandError(xrl::client::kExitUsage, std::string(file.status().message()));
    if (file->exposed) {
      // A warning, not a refusal: the client only uses the token; xrld refuses such a file.
      std::cerr << "xrlctl: warning: "
                << xrl::util::ExposedSecretMessage(global.token_file, "--token-file", file->mode)
                << "\n";
    }
    global.token = std::move(file->secret);
  });
  app.add_option("--timeout", global.timeout_seconds, "Deadline of each RPC in seconds (1..3600)")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();

  CLI::App* envs = app.add_subcommand("envs", "Environments hosted by xrld");
  envs->require_subcommand(1);
  xrl::client::RegisterEnvsList(*envs, global);
  xrl::client::RegisterEnvsAdd(*envs, global);
  xrl::client::RegisterEnvsRemove(*envs, global);
  CLI::App* env = app.add_subcommand("env", "Drive one environment");
  env->require_subcommand(1);
  xrl::client::RegisterEnvReset(*env, global);
  xrl::client::RegisterEnvReplay(*env, global);
  CLI::App* submit = app.add_subcommand("submit", "Submit a job");
  submit->require_subcommand(1);
  xrl::client::RegisterSubmitTrain(*submit, global);
  xrl::client::RegisterSubmitCollect(*submit, global);
  xrl::client::RegisterSubmitDistill(*submit, global);
  xrl::client::RegisterSubmitEvaluate(*submit, global);
  CLI::App* jobs = app.add_subcommand("jobs", "Inspect and control jobs");
  jobs->require_subcommand(1);
  xrl::client::RegisterJobsList(*jobs, global);
  xrl::client::RegisterJobsGet(*jobs, global);
  xrl::client::RegisterJobsWatch(*jobs, global);
  xrl::client::RegisterJobsCancel(*jobs, global);
  xrl::client::RegisterJobsDelete(*jobs, global);
  xrl::client::RegisterDatasetsUpload(app, global);
  xrl::client::RegisterTeachersImport(app, global);
  xrl::client::RegisterRulesGet(app, global);
  xrl::client::RegisterExplain(app, global);
  xrl::client::RegisterArtifactsDownload(app, global);
  xrl::client::RegisterPipeline(app, global);
  xrl::client::RegisterReportDownload(app, global);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? xrl::client::kExitOk : xrl::client::kExitUsage;
  } catch (const CommandError& e) {
    std::cerr << "xrlctl: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "xrlctl: unexpected error: " << e.what() << "\n";
    return xrl::client::kExitFailure;
  }
  return xrl::client::kExitOk;
}
