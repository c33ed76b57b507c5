// xrlctl explain: why a teacher or student chooses its action for one observation.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"

namespace xrl::client {

void RegisterExplain(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* explain = app.add_subcommand("explain", "Explain one decision of a teacher or student");
  explain->add_option("ID", args->id, "Id of a train or distill job")->required();
  explain->add_option("--obs", args->obs, "Observation, comma-separated")
      ->required()
      ->delimiter(',');
  explain->callback([&global, args] {
    absl::StatusOr<v1::ExplainResponse> r = MakeArtifactClient(global).Explain(args->id, args->obs);
    ThrowIfError(r.status(), "explain");
    const nlohmann::json e = nlohmann::json::parse(r->explanation_json());
    if (global.output == "json") {
      std::cout << e.dump() << "\n";
      return;
    }
    std::cout << "action: " << r->action() << " (" << r->action_name() << ")\n";
    if (e.contains("path")) {
      for (const auto& step : e["path"])
        std::cout << "  because " << step["text"].get<std::string>() << "\n";
    }
    if (e.contains("contributions")) {
      for (const auto& c : e["contributions"]) {
        std::cout << "  " << c["action_name"].get<std::string>() << ": logit " << c["logit"]
                  << "\n";
      }
    }
    if (e.contains("value")) std::cout << "  value estimate " << e["value"] << "\n";
  });
}

}  // namespace xrl::client
