// xrlctl pipeline: the paper's experiment as one server job, followed live, its results table
// and its report.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/agent_table.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/enum_names.h"
#include "client/flag_terms.h"
#include "client/job_fields.h"
#include "client/job_printer.h"
#include "client/report_bundle.h"
#include "client/report_fetch.h"
#include "client/seed_flag.h"
#include "client/spec_builders.h"
#include "client/tune_flags.h"

namespace xrl::client {
namespace {

struct PipelineArgs {
  PipelineFlags flags;
  // Copied into flags' optionals when given.
  int64_t timesteps = 0;
  int32_t steps = 0;
  int32_t episodes = 0;
  int64_t tune_budget = 0;
  std::string q_estimator;
  int32_t tune_search_episodes = 0;
  uint64_t tune_seed = 0;
  int32_t exhaustive_grid = 0;
  std::string out = "xrl-report";
  bool overwrite = false;
  bool wait = false;
  bool watch = false;
};

// Prints what changed since the last update: child jobs' states on stderr, and (table output)
// a line per agent whose evaluation finished.
class PipelineFollower {
 public:
  explicit PipelineFollower(bool lines) : lines_(lines) {}

  void Update(const v1::Job& update) {
    const v1::PipelineMetrics& m = update.metrics().pipeline();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    for (const v1::PipelineChild& c : m.children()) {
      v1::JobState& known = child_states_[c.id()];
      if (known != c.state() && c.state() != v1::QUEUED) {
        std::cerr << absl::StrFormat("[%6.1fs] %s %-32s %s\n", elapsed, c.id(), c.role(),
                                     StateName(c.state()));
      }
      known = c.state();
    }
    for (const v1::AgentResult& agent : m.agents()) {
      if (printed_.insert(AgentKey(agent)).second && lines_) {
        std::cout << AgentLine(agent) << std::endl;
      }
    }
  }

 private:
  const bool lines_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::set<std::string> printed_;
  std::map<std::string, v1::JobState> child_states_;
};

void DownloadAndSay(const GlobalOptions& global, const v1::Job& job, const std::string& dir,
                    bool overwrite, std::ostream& out) {
  ArtifactClient artifacts = MakeArtifactClient(global);
  absl::StatusOr<std::vector<std::string>> files = FetchReport(artifacts, job, dir, overwrite);
  ThrowIfError(files.status(), "report");
  out << "report: " << (std::filesystem::path(dir) / "index.html").string() << " (" << files->size()
      << " files)\n";
}

void RunPipeline(const GlobalOptions& global, const PipelineArgs& args) {
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(args.flags);
  ThrowIfError(spec.status(), "pipeline");
  // Refused before the work starts, not after it is done.
  if (args.wait || args.watch) {
    ThrowIfError(CheckReportDestination(args.out, args.overwrite), "pipeline");
  }
  v1::JobSpec job_spec;
  *job_spec.mutable_pipeline() = *spec;
  JobClient client = MakeJobClient(global);
  absl::StatusOr<v1::Job> job = client.Submit(job_spec);
  ThrowIfError(InFlagTerms(job.status(), job_spec), "submit pipeline");
  if (!args.wait && !args.watch) {
    PrintJob(*job, global, std::cout);
    return;
  }
  const bool table = global.output == "table";
  if (table) {
    std::cout << "pipeline " << job->id() << ": "
              << absl::StrJoin(job->spec().pipeline().env_ids(), ", ") << "\n";
  }
  PipelineFollower follower(table);
  absl::StatusOr<v1::Job> last = client.Watch(job->id(), [&](const v1::Job& update) {
    if (args.watch) follower.Update(update);
  });
  ThrowIfError(last.status(), "watch pipeline");
  if (last->state() != v1::SUCCEEDED) {
    PrintJob(*last, global, std::cout);
    throw CommandError(kExitFailure,
                       absl::StrCat("pipeline ", last->id(), " ", StateName(last->state()),
                                    last->has_error() ? ": " + last->error().message() : ""));
  }
  if (table) {
    const v1::PipelineResult& result = last->response().pipeline();
    std::cout << "\n";
    PrintAgentTable(AgentsOf(result), std::cout);
    std::cout << "\npipeline " << last->id() << " done in " << Number(result.wall_seconds())
              << " s\n";
  } else {
    PrintJob(*last, global, std::cout);
  }
  DownloadAndSay(global, *last, args.out, args.overwrite, table ? std::cout : std::cerr);
}

}  // namespace

void RegisterPipeline(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<PipelineArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pipeline",
      "Run the paper's experiment as server jobs: train the PPO teacher, collect 10,000 steps, "
      "distil trees of depth 1-4 and a logistic regression (continuous actions: regression "
      "trees and a linear student), evaluate all, build the report");
  cmd->add_option("--env", args->flags.envs,
                  "Environment id(s), comma-separated, or sets: 'paper' (CartPole-v1, "
                  "MountainCar-v0, Acrobot-v1; 'all' means the same, as before), 'continuous' "
                  "(Pendulum-v1, MountainCarContinuous-v0); 'paper,continuous' is all five. "
                  "Required unless --teacher is given (then: the teachers' environments)")
      ->delimiter(',');
  AddSeedFlag(cmd, &args->flags.seed, "Teacher seed");
  CLI::Option* timesteps =
      cmd->add_option("--timesteps", args->timesteps,
                      "Teacher training steps, 1..1e9 (default: each preset's)")
          ->check(CLI::Range(int64_t{1}, int64_t{1000000000}));
  CLI::Option* steps =
      cmd->add_option("--steps", args->steps, "Dataset steps, 1..1e7 (default 10000)")
          ->check(CLI::Range(1, 10000000));
  CLI::Option* episodes =
      cmd->add_option("--episodes", args->episodes, "Evaluation episodes, 1..100000 (default 100)")
          ->check(CLI::Range(1, 100000));
  cmd->add_option("--depths", args->flags.depths,
                  "Tree max depths, comma-separated, each 1..32 (default 1,2,3,4)")
      ->delimiter(',')
      ->check(CLI::Range(1, 32));
  cmd->add_option("--methods", args->flags.methods,
                  "Distillation methods, comma-separated: bc (default), dagger, viper, tune")
      ->delimiter(',')
      ->check(CLI::IsMember(MethodNames()));
  cmd->add_flag("--frontier", args->flags.frontier,
                "The tree-size frontier: depths 1-6 by bc, dagger and viper (unless --depths or "
                "--methods say otherwise)");
  cmd->add_flag("--no-logreg", args->flags.no_logreg, "Skip the logistic-regression students");
  cmd->add_option("--teacher", args->flags.teachers,
                  "Use this teacher (the id of an import job, an ONNX teacher from 'teachers "
                  "import', or of a train job) for its environment instead of training one; "
                  "repeat for several environments (each must be in --env)")
      ->delimiter(',')
      ->allow_extra_args(false);
  CLI::Option* q_estimator =
      cmd->add_option("--q-estimator", args->q_estimator,
                      "viper children: critic (default) or rollout (teacher rollouts after each "
                      "action)")
          ->check(CLI::IsMember(QEstimatorNames()));
  CLI::Option* tune_budget =
      cmd->add_option("--tune-budget", args->tune_budget,
                      "tune children: search-set evaluations, 1..1e7 (default 3000)")
          ->check(CLI::Range(int64_t{1}, int64_t{10000000}));
  CLI::Option* tune_search =
      cmd->add_option("--tune-search-episodes", args->tune_search_episodes,
                      "tune children: search episodes, 1..100000 (default 200)")
          ->check(CLI::Range(1, 100000));
  CLI::Option* tune_seed =
      AddSeedFlag(cmd, &args->tune_seed, "tune children: CMA-ES seed, default 0", "--tune-seed");
  CLI::Option* grid = AddExhaustiveGridFlag(cmd, &args->exhaustive_grid);
  cmd->add_option("--out", args->out,
                  "With --wait or --watch: the folder the report is downloaded to once the "
                  "pipeline is done (open DIR/index.html); refused before submitting if it exists "
                  "and is not empty, unless --overwrite")
      ->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite,
                "Replace an existing report folder --out whole (its earlier files are removed)");
  CLI::Option* wait = cmd->add_flag("--wait", args->wait, "Wait, then print the results table");
  CLI::Option* watch = cmd->add_flag(
      "--watch", args->watch, "Follow it: each child job on stderr, each result row as it comes");
  wait->excludes(watch);
  cmd->callback([&global, args, timesteps, steps, episodes, q_estimator, tune_budget, tune_search,
                 tune_seed, grid] {
    if (args->flags.envs.empty() && args->flags.teachers.empty()) {
      throw CommandError(kExitUsage, "pipeline: --env is required (or --teacher)");
    }
    if (q_estimator->count() > 0) args->flags.q_estimator = args->q_estimator;
    if (tune_budget->count() > 0) args->flags.tune_budget = args->tune_budget;
    if (tune_search->count() > 0) args->flags.tune_search_episodes = args->tune_search_episodes;
    if (tune_seed->count() > 0) args->flags.tune_seed = args->tune_seed;
    if (grid->count() > 0) args->flags.exhaustive_grid = args->exhaustive_grid;
    if (timesteps->count() > 0) args->flags.timesteps = args->timesteps;
    if (steps->count() > 0) args->flags.steps = args->steps;
    if (episodes->count() > 0) args->flags.episodes = args->episodes;
    RunPipeline(global, *args);
  });
}

}  // namespace xrl::client
