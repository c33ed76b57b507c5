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
      "explain", "Explain one decision of a teacher or student (-o json: the Explanation)");
  explain->add_option("ID", args->id, "Id of a train or distill job")->required();
  explain->add_option("--obs", args->obs, "Observation, comma-separated")
      ->required()
      ->delimiter(',');
  explain->callback([&global, args] {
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
