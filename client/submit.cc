// xrlctl submit train|collect|distill|evaluate: queue a job, optionally wait for or watch it.
#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/job_printer.h"
#include "core/util/file_io.h"

namespace xrl::client {
namespace {

struct SubmitArgs {
  v1::SubmitJobRequest request;
  std::string config_file;
  bool wait = false;
  bool watch = false;
  // Flag storage (protobuf fields cannot be bound directly).
  std::string env_id, reference, student;
  uint64_t seed = 0;
  int64_t timesteps = 0;
  int count = 0;
  int max_depth = 0;
};

// Submits, then waits or watches as asked and prints the job. A job that did not succeed is a
// failure (exit 1) when waited for.
void SubmitAndReport(const GlobalOptions& global, const SubmitArgs& args) {
  JobClient client = MakeJobClient(global);
  absl::StatusOr<v1::Job> job = client.Submit(args.request);
  ThrowIfError(job.status(), "submit");
  if (!args.wait && !args.watch) {
    PrintJob(*job, global, std::cout);
    return;
  }
  std::optional<ProgressReporter> progress;
  if (args.watch) progress.emplace();
  absl::StatusOr<v1::Job> last = client.Watch(job->id(), [&](const v1::Job& update) {
    if (progress.has_value()) progress->Update(update);
  });
  progress.reset();
  ThrowIfError(last.status(), "watch");
  PrintJob(*last, global, std::cout);
  if (last->state() != v1::SUCCEEDED) {
    throw CommandError(kExitFailure,
                       absl::StrCat("job ", last->id(), " ", StateName(last->state()),
                                    last->has_error() ? ": " + last->error().message() : ""));
  }
}

void AddWaitFlags(CLI::App* cmd, SubmitArgs* args) {
  CLI::Option* wait = cmd->add_flag("--wait", args->wait, "Wait until the job is done");
  CLI::Option* watch = cmd->add_flag(
      "--watch", args->watch,
      "Follow the job until done: a progress bar on a terminal, else a line per update");
  wait->excludes(watch);
}

}  // namespace

void RegisterSubmit(CLI::App& app, const GlobalOptions& global) {
  CLI::App* submit = app.add_subcommand("submit", "Submit a job");
  submit->require_subcommand(1);

  auto train_args = std::make_shared<SubmitArgs>();
  CLI::App* train = submit->add_subcommand("train", "Train a PPO teacher");
  train->add_option("--env", train_args->env_id, "Environment id")->required();
  train->add_option("--seed", train_args->seed, "Seed (0..2^64-1)");
  train->add_option("--timesteps", train_args->timesteps, "Environment steps (0 = preset)")
      ->check(CLI::Range(int64_t{0}, int64_t{1000000000}));
  train->add_option("--config", train_args->config_file, "JSON file of PPO overrides")
      ->check(CLI::ExistingFile);
  AddWaitFlags(train, train_args.get());
  train->callback([&global, train_args] {
    v1::TrainSpec* spec = train_args->request.mutable_train();
    spec->set_env_id(train_args->env_id);
    spec->set_seed(train_args->seed);
    spec->set_timesteps(train_args->timesteps);
    if (!train_args->config_file.empty()) {
      absl::StatusOr<std::string> text = util::ReadFile(train_args->config_file);
      ThrowIfError(text.status(), "--config");
      spec->set_config_json(*text);
    }
    SubmitAndReport(global, *train_args);
  });

  auto collect_args = std::make_shared<SubmitArgs>();
  CLI::App* collect = submit->add_subcommand("collect", "Collect a dataset from a teacher");
  collect->add_option("--teacher", collect_args->reference, "Id of a train job")->required();
  CLI::Option* steps = collect->add_option("--steps", collect_args->count, "Steps (1..1e7)")
                           ->check(CLI::Range(1, 10000000));
  CLI::Option* collect_seed = collect->add_option("--seed", collect_args->seed, "Seed");
  AddWaitFlags(collect, collect_args.get());
  collect->callback([&global, collect_args, steps, collect_seed] {
    v1::CollectSpec* spec = collect_args->request.mutable_collect();
    spec->set_teacher(collect_args->reference);
    if (steps->count() > 0) spec->set_steps(collect_args->count);
    if (collect_seed->count() > 0) spec->set_seed(collect_args->seed);
    SubmitAndReport(global, *collect_args);
  });

  auto distill_args = std::make_shared<SubmitArgs>();
  CLI::App* distill = submit->add_subcommand("distill", "Fit a student to a dataset");
  distill->add_option("--dataset", distill_args->reference, "Id of a collect job")->required();
  distill->add_option("--student", distill_args->student, "tree or logreg")
      ->required()
      ->check(CLI::IsMember({"tree", "logreg"}));
  CLI::Option* depth =
      distill->add_option("--max-depth", distill_args->max_depth, "Tree depth 1..32")
          ->check(CLI::Range(1, 32));
  AddWaitFlags(distill, distill_args.get());
  distill->callback([&global, distill_args, depth] {
    v1::DistillSpec* spec = distill_args->request.mutable_distill();
    spec->set_dataset(distill_args->reference);
    spec->set_student(distill_args->student);
    if (depth->count() > 0) spec->set_max_depth(distill_args->max_depth);
    SubmitAndReport(global, *distill_args);
  });

  auto evaluate_args = std::make_shared<SubmitArgs>();
  CLI::App* evaluate = submit->add_subcommand("evaluate", "Evaluate a teacher or student");
  evaluate->add_option("--policy", evaluate_args->reference, "Id of a train or distill job")
      ->required();
  CLI::Option* episodes =
      evaluate->add_option("--episodes", evaluate_args->count, "Episodes (1..100000)")
          ->check(CLI::Range(1, 100000));
  CLI::Option* evaluate_seed = evaluate->add_option("--seed", evaluate_args->seed, "Seed");
  AddWaitFlags(evaluate, evaluate_args.get());
  evaluate->callback([&global, evaluate_args, episodes, evaluate_seed] {
    v1::EvaluateSpec* spec = evaluate_args->request.mutable_evaluate();
    spec->set_policy(evaluate_args->reference);
    if (episodes->count() > 0) spec->set_episodes(evaluate_args->count);
    if (evaluate_seed->count() > 0) spec->set_seed(evaluate_args->seed);
    SubmitAndReport(global, *evaluate_args);
  });
}

}  // namespace xrl::client
