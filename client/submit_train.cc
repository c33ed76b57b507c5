// xrlctl submit train: train a PPO teacher.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/ppo_config_help.h"
#include "client/seed_flag.h"
#include "client/spec_builders.h"
#include "client/submit_common.h"

namespace xrl::client {
namespace {

struct TrainArgs {
  TrainFlags flags;
  int64_t timesteps = 0;  // copied into flags.timesteps when given
  WaitFlags wait;
};

}  // namespace

void RegisterSubmitTrain(CLI::App& submit, const GlobalOptions& global) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* train = submit.add_subcommand("train", "Train a PPO teacher");
  train->add_option("--env", args->flags.env_id, "Environment id")->required();
  AddSeedFlag(train, &args->flags.seed, "Seed of initialisation, sampling and the environments");
  CLI::Option* timesteps = train
                               ->add_option("--timesteps", args->timesteps,
                                            "Environment steps, 1..1e9 (default: the preset's)")
                               ->check(CLI::Range(int64_t{1}, int64_t{1000000000}));
  train
      ->add_option("--config", args->flags.config_file,
                   "JSON object of PPO overrides (e.g. {\"n_steps\": 256}; the keys are listed "
                   "below), at most 1 MiB; an unknown key or a mistyped value is refused (exit 1)")
      ->check(CLI::ExistingFile);
  train->footer([] {
    return "PPO config keys (--config), their allowed values and each environment's preset:\n" +
           PpoConfigKeysHelp();
  });
  AddWaitFlags(train, &args->wait);
  train->callback([&global, args, timesteps] {
    if (timesteps->count() > 0) args->flags.timesteps = args->timesteps;
    absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(args->flags);
    ThrowIfError(spec.status(), "submit train");
    v1::JobSpec job;
    *job.mutable_train() = *std::move(spec);
    SubmitAndReport(global, job, args->wait);
  });
}

}  // namespace xrl::client
