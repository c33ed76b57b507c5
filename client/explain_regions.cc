// xrlctl explain regions: the leaves of a tree (boxes of the observation space) that meet a query
// box, and whether the tree ever chooses an action inside it.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/explanation_printer.h"
#include "client/job_printer.h"
#include "client/region_query.h"

namespace xrl::client {
namespace {

struct RegionArgs {
  std::string id;
  std::string where;
  std::string action;
};

// The environment of distill job `id`, from the server's registry; nullopt when the job or its
// environment cannot be found (QueryRegions then says why).
std::optional<v1::EnvironmentSpec> DistillEnv(const GlobalOptions& global, const std::string& id) {
  absl::StatusOr<v1::Job> job = MakeJobClient(global).Get(id, v1::JOB_VIEW_BASIC);
  if (!job.ok() || !job->spec().has_distill()) return std::nullopt;
  absl::StatusOr<v1::ListEnvironmentsResponse> envs = MakeEnvClient(global).ListEnvironments();
  if (!envs.ok()) return std::nullopt;
  for (const v1::EnvironmentSpec& env : envs->environments()) {
    if (env.id() == job->spec().distill().env_id()) return env;
  }
  return std::nullopt;
}

}  // namespace

void RegisterExplainRegions(CLI::App& explain, const GlobalOptions& global) {
  auto args = std::make_shared<RegionArgs>();
  CLI::App* regions = explain.add_subcommand(
      "regions",
      "A tree's leaves that meet a box, e.g. --where \"Pole Angle>0.1,Pole Angular "
      "Velocity>0\" (-o json: the QueryRegionsResponse)");
  regions->add_option("ID", args->id, "Id of a distill job with a tree student")->required();
  regions->add_option("--where", args->where,
                      "Comma-separated bounds (<, <=, >, >=, =) by feature name, or as x3 / obs_3 "
                      "(feature 3); default: the whole space");
  regions->add_option("--action", args->action,
                      "Also answer whether the tree chooses this action in the box: its name "
                      "(any case) or its index");
  regions->callback([&global, args] {
    const std::optional<v1::EnvironmentSpec> env = DistillEnv(global, args->id);
    std::vector<std::string> features;
    std::vector<std::string> actions;
    if (env.has_value()) {
      features.assign(env->observation_names().begin(), env->observation_names().end());
      actions.assign(env->action_names().begin(), env->action_names().end());
    }
    std::string where = args->where;
    if (!features.empty()) {
      absl::StatusOr<std::string> named = WhereByFeatureName(where, features);
      ThrowIfError(named.status(), "explain regions");
      where = *named;
    }
    int action = -1;
    if (!args->action.empty()) {
      if (!actions.empty()) {
        absl::StatusOr<int> index = ActionIndex(args->action, actions);
        ThrowIfError(index.status(), "explain regions");
        action = *index;
      } else if (!absl::SimpleAtoi(args->action, &action) || action < 0) {
        throw CommandError(kExitFailure, "explain regions: --action: '" + args->action +
                                             "' is not an action index");
      }
    }
    absl::StatusOr<v1::QueryRegionsResponse> r =
        MakeArtifactClient(global).QueryRegions(args->id, where, action);
    ThrowIfError(r.status(), "explain regions");
    if (global.output == "json") {
      PrintMessageJson(*r, std::cout);
    } else {
      PrintRegions(*r, std::cout, features);
    }
  });
}

}  // namespace xrl::client
