// xrlctl explain: why a teacher or student chooses its action for one observation.
#include <iostream>
#include <memory>

#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/explanation_printer.h"
#include "client/job_printer.h"

namespace xrl::client {

void RegisterExplain(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* explain = app.add_subcommand(
      "explain",
      "Explain one decision of a teacher or student, with counterfactuals for students (-o json: "
      "the Explanation); `explain regions` queries a tree's leaves");
  explain->add_option("ID", args->id, "Id of a train, import or distill job");
  explain->add_option("--obs", args->obs, "Observation, comma-separated")->delimiter(',');
  RegisterExplainRegions(*explain, global);
  explain->callback([&global, args, explain] {
    // `explain regions ...` runs its own callback; plain `explain` needs an observation.
    if (explain->got_subcommand("regions")) return;
    if (args->obs.empty()) throw CommandError(kExitUsage, "explain: --obs is required");
    if (args->id.empty()) throw CommandError(kExitUsage, "explain: the job ID is required");
    absl::StatusOr<v1::ExplainResponse> r = MakeArtifactClient(global).Explain(args->id, args->obs);
    ThrowIfError(r.status(), "explain");
    if (global.output == "json") {
      PrintMessageJson(r->explanation(), std::cout);
    } else {
      PrintExplanation(r->explanation(), std::cout);
    }
  });
}

}  // namespace xrl::client
