// xrlctl rules get: a distilled student's rules (a tree as JSON, text or DOT) or the student as a
// model to deploy (ONNX, or a C99 function), printed or saved.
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
  auto c_name = std::make_shared<std::string>();
  CLI::App* rules = app.add_subcommand("rules", "Rules of distilled students, and their exports");
  rules->require_subcommand(1);
  CLI::App* get = rules->add_subcommand(
      "get",
      "Print or save a tree's rules (json, text, dot) or a tree or logistic regression as "
      "ONNX (onnx, needs --out) or C99 source (c); a train job's teacher as ONNX (onnx), "
      "which `teachers import` reads back");
  get->add_option("ID", args->id, "Id of a distill job (or of a train job for onnx)")->required();
  get->add_option("--format", args->format, "json, text, dot, onnx or c")
      ->check(CLI::IsMember({"json", "text", "dot", "onnx", "c"}))
      ->capture_default_str();
  get->add_option("--c-name", *c_name,
                  "With --format c: the function is xrl_policy_<NAME> ([A-Za-z0-9_], 1..64 "
                  "characters; default: env and student, e.g. cartpole_v1_tree)");
  get->add_option("--out", args->out, "Write to this file instead of stdout");
  get->callback([&global, args, c_name] {
    if (args->format == "onnx" && args->out.empty()) {
      throw CommandError(kExitUsage, "rules get: --format onnx writes a binary file: give --out");
    }
    if (!c_name->empty() && args->format != "c") {
      throw CommandError(kExitUsage, "rules get: --c-name needs --format c");
    }
    absl::StatusOr<v1::GetRulesResponse> r =
        MakeArtifactClient(global).GetRules(args->id, args->format, *c_name);
    ThrowIfError(r.status(), "rules get");
    Emit(args->format == "onnx" ? r->data() : r->content(), args->out);
  });
}

}  // namespace xrl::client
