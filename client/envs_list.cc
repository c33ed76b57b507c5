// xrlctl envs list: the registered environments, built-in and added at run time.
#include <iostream>
#include <string>
#include <vector>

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

// "2" for two discrete actions; "Box [-2.0, 2.0]" for one float32 action component; several
// components are listed one interval each.
std::string ActionsCell(const v1::EnvironmentSpec& e) {
  if (!e.has_action_space()) return absl::StrCat(e.num_actions());
  std::vector<std::string> intervals;
  const v1::BoxSpace& box = e.action_space();
  for (int i = 0; i < box.low_size() && i < box.high_size(); ++i) {
    intervals.push_back(
        absl::StrCat("[", ShortestDouble(box.low(i)), ", ", ShortestDouble(box.high(i)), "]"));
  }
  return absl::StrCat("Box ", absl::StrJoin(intervals, " x "));
}

void PrintJson(const v1::ListEnvironmentsResponse& response) {
  JsonWriter w;
  w.BeginArray();
  for (const v1::EnvironmentSpec& e : response.environments()) {
    w.BeginObject().Key("id").String(e.id());
    w.Key("observation_low").Doubles(AsSpan(e.observation_space().low()));
    w.Key("observation_high").Doubles(AsSpan(e.observation_space().high()));
    w.Key("num_actions").Int(e.num_actions());
    // null for a discrete environment; float32 bounds otherwise.
    w.Key("action_space");
    if (e.has_action_space()) {
      w.BeginObject().Key("dtype").String("float32");
      w.Key("low").Doubles(AsSpan(e.action_space().low()));
      w.Key("high").Doubles(AsSpan(e.action_space().high()));
      w.EndObject();
    } else {
      w.Null();
    }
    w.Key("max_episode_steps").Int(e.max_episode_steps());
    w.Key("reward_threshold");
    if (e.has_reward_threshold()) {
      w.Double(e.reward_threshold());
    } else {
      w.Null();
    }
    for (const auto& [key, names] : {std::pair{"observation_names", &e.observation_names()},
                                     std::pair{"action_names", &e.action_names()},
                                     std::pair{"state_names", &e.state_names()}}) {
      w.Key(key).BeginArray();
      for (const std::string& n : *names) w.String(n);
      w.EndArray();
    }
    w.Key("state_low").Doubles(AsSpan(e.state_low()));
    w.Key("state_high").Doubles(AsSpan(e.state_high()));
    // "builtin", or "remote HOST:PORT" for one added by `envs add`.
    w.Key("source").String(e.source().empty() ? "builtin" : e.source());
    if (!e.ppo_preset().empty()) w.Key("ppo_preset").String(e.ppo_preset());
    w.EndObject();
  }
  w.EndArray();
  std::cout << w.str() << "\n";
}

void PrintTable(const v1::ListEnvironmentsResponse& response) {
  TablePrinter table({"ID", "SOURCE", "OBS", "ACTIONS", "MAX STEPS", "THRESHOLD",
                      "OBSERVATION NAMES", "ACTION NAMES"});
  for (const v1::EnvironmentSpec& e : response.environments()) {
    table.AddRow({e.id(), e.source().empty() ? "builtin" : e.source(),
                  absl::StrCat(e.observation_names_size()), ActionsCell(e),
                  absl::StrCat(e.max_episode_steps()),
                  e.has_reward_threshold() ? absl::StrCat(e.reward_threshold()) : "-",
                  absl::StrJoin(e.observation_names(), ", "),
                  absl::StrJoin(e.action_names(), ", ")});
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
