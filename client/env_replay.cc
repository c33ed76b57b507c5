// xrlctl env replay: steps golden-format records through xrld and checks them exactly.
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/replay.h"
#include "core/util/json_parse.h"

namespace xrl::client {
namespace {

struct ReplayArgs {
  std::string input;
  std::string out;
};

struct Summary {
  int records = 0;
  int episodes = 0;
  int steps = 0;
  int checked = 0;
  int differ = 0;
  std::string first_difference;
};

void Run(const GlobalOptions& global, const ReplayArgs& args) {
  std::ifstream in(args.input);
  if (!in)
    throw CommandError(kExitFailure, absl::StrCat("env replay: cannot open '", args.input, "'"));
  std::ofstream out_file;
  if (!args.out.empty()) {
    out_file.open(args.out, std::ios::trunc);
    if (!out_file) {
      throw CommandError(kExitFailure, absl::StrCat("env replay: cannot write '", args.out, "'"));
    }
  }
  std::ostream& out = args.out.empty() ? std::cout : out_file;

  EnvClient client = MakeEnvClient(global);
  Summary sum;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = absl::StrCat(args.input, ":", line_no);
    absl::StatusOr<nlohmann::json> record = util::ParseJson(line, where);
    if (!record.ok()) throw CommandError(kExitFailure, std::string(record.status().message()));
    absl::StatusOr<ReplayOutcome> outcome = ReplayRecord(client, *record);
    ThrowIfError(outcome.status(), where);
    out << outcome->output_line << "\n";
    ++sum.records;
    sum.episodes += outcome->is_episode ? 1 : 0;
    sum.steps += outcome->steps;
    sum.checked += outcome->fields_checked;
    if (!outcome->first_divergence.empty()) {
      if (sum.differ == 0) {
        sum.first_difference = absl::StrCat(where, ": ", outcome->first_divergence);
      }
      ++sum.differ;
    }
  }
  out.flush();
  if (!out) throw CommandError(kExitFailure, "env replay: writing the output failed");
  std::cerr << "replayed " << sum.records << " records (" << sum.episodes << " episodes, "
            << sum.steps << " steps) from " << args.input << ": " << sum.checked
            << " expected values checked, " << sum.records - sum.differ << " records match, "
            << sum.differ << " differ";
  if (sum.differ > 0) std::cerr << "; first difference at " << sum.first_difference;
  std::cerr << "\n";
  if (sum.differ > 0) throw CommandError(kExitFailure, "env replay: results differ from the input");
}

}  // namespace

void RegisterEnvReplay(CLI::App& env, const GlobalOptions& global) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* replay = env.add_subcommand(
      "replay", "Replay golden-format JSONL records through xrld and compare exactly");
  replay->add_option("FILE", args->input, "JSONL file of transition or episode records")
      ->required();
  replay->add_option("--out", args->out,
                     "Write one result object per record here (default stdout)");
  replay->callback([&global, args] { Run(global, *args); });
}

}  // namespace xrl::client
