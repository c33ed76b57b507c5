// xrlctl rules get: a distilled tree's rules as JSON, text or DOT.
#include <iostream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "client/artifact_args.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"

namespace xrl::client {

void RegisterRulesGet(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ArtifactArgs>();
  CLI::App* rules = app.add_subcommand("rules", "Rules of distilled trees");
  rules->require_subcommand(1);
  CLI::App* get = rules->add_subcommand("get", "Print or save a tree's rules");
  get->add_option("ID", args->id, "Id of a distill job")->required();
  get->add_option("--format", args->format, "json, text or dot")
      ->check(CLI::IsMember({"json", "text", "dot"}))
      ->capture_default_str();
  get->add_option("--out", args->out, "Write to this file instead of stdout");
  get->callback([&global, args] {
    absl::StatusOr<v1::GetRulesResponse> r =
        MakeArtifactClient(global).GetRules(args->id, args->format);
    ThrowIfError(r.status(), "rules get");
    Emit(r->content(), args->out);
  });
}

}  // namespace xrl::client
