// xrlctl envs list: the registered environments.
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/json_writer.h"
#include "client/proto_span.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

void PrintJson(const v1::ListEnvironmentsResponse& response) {
  JsonWriter w;
  w.BeginArray();
  for (const v1::EnvironmentSpec& e : response.environments()) {
    w.BeginObject().Key("id").String(e.id());
    w.Key("observation_low").Doubles(AsSpan(e.observation_space().low()));
    w.Key("observation_high").Doubles(AsSpan(e.observation_space().high()));
    w.Key("num_actions").Int(e.num_actions());
    w.Key("max_episode_steps").Int(e.max_episode_steps());
    w.Key("reward_threshold").Double(e.reward_threshold());
    for (const auto& [key, names] : {std::pair{"observation_names", &e.observation_names()},
                                     std::pair{"action_names", &e.action_names()},
                                     std::pair{"state_names", &e.state_names()}}) {
      w.Key(key).BeginArray();
      for (const std::string& n : *names) w.String(n);
      w.EndArray();
    }
    w.EndObject();
  }
  w.EndArray();
  std::cout << w.str() << "\n";
}

void PrintTable(const v1::ListEnvironmentsResponse& response) {
  TablePrinter table({"ID", "OBS", "ACTIONS", "MAX STEPS", "THRESHOLD", "OBSERVATION NAMES"});
  for (const v1::EnvironmentSpec& e : response.environments()) {
    table.AddRow({e.id(), absl::StrCat(e.observation_names_size()), absl::StrCat(e.num_actions()),
                  absl::StrCat(e.max_episode_steps()), absl::StrCat(e.reward_threshold()),
                  absl::StrJoin(e.observation_names(), ", ")});
  }
  table.Print(std::cout);
}

}  // namespace

void RegisterEnvsList(CLI::App& envs, const GlobalOptions& global) {
  CLI::App* list = envs.add_subcommand("list", "List the environments xrld hosts");
  list->callback([&global] {
    EnvClient client = MakeEnvClient(global);
    absl::StatusOr<v1::ListEnvironmentsResponse> response = client.ListEnvironments();
    ThrowIfError(response.status(), "envs list");
    if (global.output == "json") {
      PrintJson(*response);
    } else {
      PrintTable(*response);
    }
  });
}

}  // namespace xrl::client
