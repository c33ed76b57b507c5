// xrlctl explain regions: the leaves of a tree (boxes of the observation space) that meet a query
// box, and whether the tree ever chooses an action inside it.
#include <iostream>
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/explanation_printer.h"
#include "client/job_printer.h"

namespace xrl::client {
namespace {

struct RegionArgs {
  std::string id;
  std::string where;
  int action = -1;
};

}  // namespace

void RegisterExplainRegions(CLI::App& explain, const GlobalOptions& global) {
  auto args = std::make_shared<RegionArgs>();
  CLI::App* regions = explain.add_subcommand(
      "regions",
      "A tree's leaves that meet a box, e.g. --where \"Pole Angle>0.1,Pole Angular "
      "Velocity>0\" (-o json: the QueryRegionsResponse)");
  regions->add_option("ID", args->id, "Id of a distill job with a tree student")->required();
  regions->add_option("--where", args->where,
                      "Comma-separated bounds by feature name (<, <=, >, >=, =); default: the "
                      "whole space");
  regions
      ->add_option("--action", args->action,
                   "Also answer whether the tree chooses this action (index) in the box")
      ->check(CLI::Range(0, 1 << 20));
  regions->callback([&global, args] {
    absl::StatusOr<v1::QueryRegionsResponse> r =
        MakeArtifactClient(global).QueryRegions(args->id, args->where, args->action);
    ThrowIfError(r.status(), "explain regions");
    if (global.output == "json") {
      PrintMessageJson(*r, std::cout);
    } else {
      PrintRegions(*r, std::cout);
    }
  });
}

}  // namespace xrl::client
