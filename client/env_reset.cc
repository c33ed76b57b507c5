// xrlctl env reset: the initial state and observation of an environment for a seed or state.
#include <iostream>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/json_writer.h"
#include "client/proto_span.h"
#include "client/seed_flag.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

struct ResetArgs {
  std::string env_id;
  uint64_t seed = 0;
  std::vector<double> state;
};

}  // namespace

void RegisterEnvReset(CLI::App& env, const GlobalOptions& global) {
  auto args = std::make_shared<ResetArgs>();
  CLI::App* reset = env.add_subcommand("reset", "Reset an environment and print its start");
  reset->add_option("ENV_ID", args->env_id, "Environment id, e.g. CartPole-v1")->required();
  CLI::Option* seed = AddSeedFlag(reset, &args->seed, "Gymnasium reset seed");
  CLI::Option* state =
      reset->add_option("--state", args->state, "Explicit internal state, comma-separated")
          ->delimiter(',');
  seed->excludes(state);
  reset->callback([&global, args, seed] {
    if (seed->count() == 0 && args->state.empty()) {
      throw CommandError(kExitUsage, "env reset: one of --seed or --state is required");
    }
    EnvClient client = MakeEnvClient(global);
    absl::StatusOr<v1::ResetSessionResponse> response = client.NewSession(
        args->env_id, seed->count() > 0 ? std::optional<uint64_t>(args->seed) : std::nullopt,
        args->state);
    ThrowIfError(response.status(), "env reset");
    // A one-shot command: the session is not kept.
    ThrowIfError(client.Close(response->session_id()), "env reset");
    if (global.output == "json") {
      JsonWriter w;
      w.BeginObject().Key("env_id").String(response->env_id());
      w.Key("state").Doubles(AsSpan(response->state()));
      w.Key("obs").Floats(AsSpan(response->observation()));
      w.EndObject();
      std::cout << w.str() << "\n";
      return;
    }
    TablePrinter table({"", "INDEX", "VALUE"});
    for (int i = 0; i < response->state_size(); ++i) {
      table.AddRow({i == 0 ? "state" : "", absl::StrCat(i), ShortestDouble(response->state(i))});
    }
    for (int i = 0; i < response->observation_size(); ++i) {
      table.AddRow({i == 0 ? "obs" : "", absl::StrCat(i),
                    ShortestDouble(static_cast<double>(response->observation(i)))});
    }
    std::cout << "environment " << response->env_id() << "\n";
    table.Print(std::cout);
  });
}

}  // namespace xrl::client
