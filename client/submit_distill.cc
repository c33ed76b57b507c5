// xrlctl submit distill: fit a student to a dataset.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/enum_names.h"
#include "client/seed_flag.h"
#include "client/spec_builders.h"
#include "client/submit_common.h"
#include "client/tune_flags.h"

namespace xrl::client {
namespace {

struct DistillArgs {
  DistillFlags flags;
  // Copied into flags' optionals when given.
  int32_t max_depth = 0;
  int32_t iterations = 0;
  int32_t steps_per_iteration = 0;
  std::string q_estimator;
  int64_t budget = 0;
  int32_t search_episodes = 0;
  uint64_t tune_seed = 0;
  int32_t exhaustive_grid = 0;
  WaitFlags wait;
};

}  // namespace

void RegisterSubmitDistill(CLI::App& submit, const GlobalOptions& global) {
  auto args = std::make_shared<DistillArgs>();
  CLI::App* distill = submit.add_subcommand("distill", "Fit a student to a dataset");
  distill->add_option("--dataset", args->flags.dataset, "Id of a collect or upload job")
      ->required();
  distill
      ->add_option("--student", args->flags.student,
                   "tree, oblique (splits on weighted sums of features) or logreg; for "
                   "continuous-action datasets tree (a regression tree), oblique or linear")
      ->required()
      ->check(CLI::IsMember(StudentNames()));
  distill
      ->add_option("--method", args->flags.method,
                   "bc (behaviour cloning), dagger, viper (DAgger weighted by how much the "
                   "action matters; both need a collect job's dataset), or tune (trees: the bc "
                   "tree's thresholds and leaf actions tuned for return on search episodes)")
      ->check(CLI::IsMember(MethodNames()))
      ->capture_default_str();
  CLI::Option* depth =
      distill->add_option("--max-depth", args->max_depth, "Tree depth, 1..32 (default 3)")
          ->check(CLI::Range(1, 32));
  distill
      ->add_option_function<int32_t>(
          "--max-split-features", [args](const int32_t& k) { args->flags.max_split_features = k; },
          "oblique: features one split may read, 1..4 (default 2; 1 is CART)")
      ->check(CLI::Range(1, 4));
  CLI::Option* iterations =
      distill
          ->add_option("--iterations", args->iterations, "DAgger/VIPER rounds, 1..100 (default 10)")
          ->check(CLI::Range(1, 100));
  CLI::Option* steps =
      distill
          ->add_option("--steps-per-iteration", args->steps_per_iteration,
                       "DAgger/VIPER steps per round, 1..1e6 (default: the dataset's size)")
          ->check(CLI::Range(1, 1000000));
  CLI::Option* q_estimator =
      distill
          ->add_option("--q-estimator", args->q_estimator,
                       "viper: how the action values are estimated: critic (the teacher's value "
                       "function, the default) or rollout (teacher rollouts after each action; "
                       "teachers without a critic, e.g. imported ones, need it)")
          ->check(CLI::IsMember(QEstimatorNames()));
  CLI::Option* budget = distill->add_option("--budget", args->budget,
                                            "tune: search-set evaluations, 1..1e7 (default 3000)");
  CLI::Option* search = distill->add_option("--search-episodes", args->search_episodes,
                                            "tune: search episodes, 1..100000 (default 200)");
  CLI::Option* tune_seed =
      AddSeedFlag(distill, &args->tune_seed, "tune: CMA-ES seed, default 0", "--tune-seed");
  CLI::Option* grid = AddExhaustiveGridFlag(distill, &args->exhaustive_grid);
  distill
      ->add_option("--options", args->flags.options_file,
                   "JSON object of student options: \"tree\" (xrl.v1.TreeOptions), \"logreg\" "
                   "(LogRegOptions), \"dagger\" (DaggerOptions), \"tune\" (TuneOptions), at most 1 "
                   "MiB; the flags above "
                   "override it; an unknown key is refused (exit 1)")
      ->check(CLI::ExistingFile);
  AddWaitFlags(distill, &args->wait);
  distill->callback(
      [&global, args, depth, iterations, steps, q_estimator, budget, search, tune_seed, grid] {
        if (q_estimator->count() > 0) args->flags.q_estimator = args->q_estimator;
        if (budget->count() > 0) args->flags.budget = args->budget;
        if (search->count() > 0) args->flags.search_episodes = args->search_episodes;
        if (tune_seed->count() > 0) args->flags.tune_seed = args->tune_seed;
        if (grid->count() > 0) args->flags.exhaustive_grid = args->exhaustive_grid;
        if (depth->count() > 0) args->flags.max_depth = args->max_depth;
        if (iterations->count() > 0) args->flags.iterations = args->iterations;
        if (steps->count() > 0) args->flags.steps_per_iteration = args->steps_per_iteration;
        absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(args->flags);
        ThrowIfError(spec.status(), "submit distill");
        v1::JobSpec job;
        *job.mutable_distill() = *std::move(spec);
        SubmitAndReport(global, job, args->wait);
      });
}

}  // namespace xrl::client
