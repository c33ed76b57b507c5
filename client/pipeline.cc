// xrlctl pipeline: the paper's experiment as one server job, its results table and its report;
// xrlctl report download: a finished pipeline's report.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "client/report_bundle.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

const std::vector<std::string> kPaperEnvs = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};

struct PipelineArgs {
  std::vector<std::string> envs;
  uint64_t seed = 0;
  int64_t timesteps = 0;
  int steps = 0;
  int episodes = 0;
  std::vector<int> depths;
  std::vector<std::string> methods;
  bool frontier = false;
  bool no_logreg = false;
  std::string out = "xrl-report";
  bool wait = false;
  bool watch = false;
};

std::string Percent(const nlohmann::json& v) {
  return v.is_number() ? absl::StrFormat("%.1f%%", 100.0 * v.get<double>()) : "-";
}

std::string FitTime(const nlohmann::json& row) {
  const double s = row.value("fit_seconds", 0.0);
  return row.value("name", "") == "teacher" ? absl::StrFormat("%.2f s", s)
                                            : absl::StrFormat("%.2f ms", 1000.0 * s);
}

// One finished agent, as printed while the pipeline runs.
std::string RowLine(const nlohmann::json& row) {
  std::string line = absl::StrFormat("%-15s %-20s return %8.1f ± %6.1f", row.value("env_id", ""),
                                     row.value("label", ""), row.value("mean_return", 0.0),
                                     row.value("std_return", 0.0));
  if (row["fidelity"].is_number()) absl::StrAppend(&line, "  fidelity ", Percent(row["fidelity"]));
  if (row.value("n_leaves", 0) > 0) absl::StrAppend(&line, "  leaves ", row.value("n_leaves", 0));
  return line;
}

void PrintResultsTable(const nlohmann::json& rows, std::ostream& out) {
  TablePrinter table(
      {"ENV", "AGENT", "MEAN RETURN", "STD", "FIDELITY", "LEAVES", "DEPTH", "FIT TIME"});
  for (const nlohmann::json& row : rows) {
    const bool tree = row.value("n_leaves", 0) > 0;
    table.AddRow({row.value("env_id", ""), row.value("label", ""),
                  absl::StrFormat("%.1f", row.value("mean_return", 0.0)),
                  absl::StrFormat("%.1f", row.value("std_return", 0.0)), Percent(row["fidelity"]),
                  tree ? std::to_string(row.value("n_leaves", 0)) : "-",
                  tree ? std::to_string(row.value("depth", 0)) : "-", FitTime(row)});
  }
  table.Print(out);
}

// Every agent row of a finished pipeline's results.
nlohmann::json ResultRows(const nlohmann::json& results) {
  nlohmann::json rows = nlohmann::json::array();
  for (const nlohmann::json& env : results.value("envs", nlohmann::json::array())) {
    for (nlohmann::json row : env.value("agents", nlohmann::json::array())) {
      row["env_id"] = env["env_id"];
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

void DownloadReport(const GlobalOptions& global, const std::string& id, const std::string& dir,
                    std::ostream& out) {
  absl::StatusOr<std::string> bytes = MakeArtifactClient(global).Download(id);
  ThrowIfError(bytes.status(), "download report");
  absl::StatusOr<std::vector<std::string>> files = WriteReportBundle(*bytes, dir);
  ThrowIfError(files.status(), "write report");
  out << "report: " << (std::filesystem::path(dir) / "index.html").string() << " (" << files->size()
      << " files)\n";
}

std::string CommandLine(const PipelineArgs& a) {
  std::string cmd = absl::StrCat("xrlctl pipeline --env ", absl::StrJoin(a.envs, ","));
  if (a.seed != 0) absl::StrAppend(&cmd, " --seed ", a.seed);
  if (a.timesteps != 0) absl::StrAppend(&cmd, " --timesteps ", a.timesteps);
  if (a.steps != 0) absl::StrAppend(&cmd, " --steps ", a.steps);
  if (a.episodes != 0) absl::StrAppend(&cmd, " --episodes ", a.episodes);
  if (a.frontier) absl::StrAppend(&cmd, " --frontier");
  if (!a.depths.empty()) absl::StrAppend(&cmd, " --depths ", absl::StrJoin(a.depths, ","));
  if (!a.methods.empty()) absl::StrAppend(&cmd, " --methods ", absl::StrJoin(a.methods, ","));
  if (a.no_logreg) absl::StrAppend(&cmd, " --no-logreg");
  return cmd;
}

void RunPipeline(const GlobalOptions& global, const PipelineArgs& args) {
  v1::SubmitJobRequest request;
  v1::PipelineSpec* spec = request.mutable_pipeline();
  std::vector<std::string> envs;
  for (const std::string& e : args.envs) {
    if (e == "all") {
      envs.insert(envs.end(), kPaperEnvs.begin(), kPaperEnvs.end());
    } else {
      envs.push_back(e);
    }
  }
  for (const std::string& e : envs) spec->add_env_ids(e);
  spec->set_seed(args.seed);
  spec->set_timesteps(args.timesteps);
  if (args.steps != 0) spec->set_steps(args.steps);
  if (args.episodes != 0) spec->set_episodes(args.episodes);
  std::vector<int> depths = args.depths;
  std::vector<std::string> methods = args.methods;
  if (args.frontier) {
    if (depths.empty()) depths = {1, 2, 3, 4, 5, 6};
    if (methods.empty()) methods = {"bc", "dagger", "viper"};
  }
  for (int d : depths) spec->add_depths(d);
  for (const std::string& m : methods) spec->add_methods(m);
  if (args.no_logreg) spec->set_logreg(false);
  spec->set_command(CommandLine(args));

  JobClient client = MakeJobClient(global);
  absl::StatusOr<v1::Job> job = client.Submit(request);
  ThrowIfError(job.status(), "submit pipeline");
  if (!args.wait && !args.watch) {
    PrintJob(*job, global, std::cout);
    return;
  }
  const bool table = global.output == "table";
  if (table) std::cout << "pipeline " << job->id() << ": " << absl::StrJoin(envs, ", ") << "\n";
  const auto start = std::chrono::steady_clock::now();
  std::set<std::string> printed_rows;
  std::map<std::string, std::string> child_states;
  absl::StatusOr<v1::Job> last = client.Watch(job->id(), [&](const v1::Job& update) {
    if (!args.watch) return;
    const nlohmann::json metrics = nlohmann::json::parse(update.metrics_json(), nullptr, false);
    if (!metrics.is_object()) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const nlohmann::json& c : metrics.value("children", nlohmann::json::array())) {
      const std::string state = c.value("state", "");
      std::string& known = child_states[c.value("id", "")];
      if (known != state && (state == "RUNNING" || state == "SUCCEEDED" || state == "FAILED" ||
                             state == "CANCELLED")) {
        std::cerr << absl::StrFormat("[%6.1fs] %s %-32s %s\n", elapsed, c.value("id", ""),
                                     c.value("role", ""), state);
      }
      known = state;
    }
    for (const nlohmann::json& row : metrics.value("rows", nlohmann::json::array())) {
      const std::string key = absl::StrCat(row.value("env_id", ""), "/", row.value("name", ""));
      if (printed_rows.insert(key).second && table) std::cout << RowLine(row) << std::endl;
    }
  });
  ThrowIfError(last.status(), "watch pipeline");
  if (last->state() != v1::SUCCEEDED) {
    PrintJob(*last, global, std::cout);
    throw CommandError(kExitFailure,
                       absl::StrCat("pipeline ", last->id(), " ", StateName(last->state()),
                                    last->has_error() ? ": " + last->error().message() : ""));
  }
  const nlohmann::json result = nlohmann::json::parse(last->response_json(), nullptr, false);
  if (table) {
    std::cout << "\n";
    PrintResultsTable(ResultRows(result.value("results", nlohmann::json::object())), std::cout);
    std::cout << absl::StrFormat("\npipeline %s done in %.1f s\n", last->id(),
                                 result.value("wall_seconds", 0.0));
  } else {
    PrintJob(*last, global, std::cout);
  }
  DownloadReport(global, last->id(), args.out, table ? std::cout : std::cerr);
}

}  // namespace

void RegisterPipeline(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<PipelineArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pipeline",
      "Run the paper's experiment as server jobs: train the PPO teacher, collect 10,000 steps, "
      "distil trees of depth 1-4 and a logistic regression, evaluate all, build the report");
  cmd->add_option("--env", args->envs,
                  "Environment id(s), comma-separated, or 'all' (CartPole-v1, MountainCar-v0, "
                  "Acrobot-v1)")
      ->required()
      ->delimiter(',');
  cmd->add_option("--seed", args->seed, "Teacher seed (0..2^63-1)")
      ->check(CLI::Range(uint64_t{0}, uint64_t{INT64_MAX}));
  cmd->add_option("--timesteps", args->timesteps, "Teacher training steps (0 = each preset's)")
      ->check(CLI::Range(int64_t{0}, int64_t{1000000000}));
  cmd->add_option("--steps", args->steps, "Dataset steps (default 10000)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--episodes", args->episodes, "Evaluation episodes (default 100)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--depths", args->depths, "Tree max depths, comma-separated (default 1,2,3,4)")
      ->delimiter(',')
      ->check(CLI::Range(1, 20));
  cmd->add_option("--methods", args->methods,
                  "Distillation methods, comma-separated: bc (default), dagger, viper")
      ->delimiter(',')
      ->check(CLI::IsMember({"bc", "dagger", "viper"}));
  cmd->add_flag("--frontier", args->frontier,
                "The tree-size frontier: depths 1-6 by bc, dagger and viper (unless --depths or "
                "--methods say otherwise)");
  cmd->add_flag("--no-logreg", args->no_logreg, "Skip the logistic-regression student");
  cmd->add_option("--out", args->out, "Directory the report is downloaded to")
      ->capture_default_str();
  CLI::Option* wait = cmd->add_flag("--wait", args->wait, "Wait, then print the results table");
  CLI::Option* watch = cmd->add_flag(
      "--watch", args->watch, "Follow it: each child job on stderr, each result row as it comes");
  wait->excludes(watch);
  cmd->callback([&global, args] { RunPipeline(global, *args); });

  auto report_args = std::make_shared<PipelineArgs>();
  auto report_id = std::make_shared<std::string>();
  CLI::App* report = app.add_subcommand("report", "Pipeline reports");
  report->require_subcommand(1);
  CLI::App* download = report->add_subcommand("download", "Download a pipeline's report");
  download->add_option("ID", *report_id, "Pipeline job id")->required();
  download->add_option("--out", report_args->out, "Directory")->capture_default_str();
  download->callback([&global, report_args, report_id] {
    DownloadReport(global, *report_id, report_args->out, std::cout);
  });
}

}  // namespace xrl::client
