// xrlctl submit train: train a PPO teacher.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/submit_common.h"
#include "core/util/file_io.h"

namespace xrl::client {

void RegisterSubmitTrain(CLI::App& submit, const GlobalOptions& global) {
  auto train_args = std::make_shared<SubmitArgs>();
  CLI::App* train = submit.add_subcommand("train", "Train a PPO teacher");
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
}

}  // namespace xrl::client
