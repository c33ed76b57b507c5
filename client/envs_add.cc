// xrlctl envs add / envs remove: environments served by the user's own process.
#include <iostream>
#include <memory>
#include <string>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"

namespace xrl::client {

void RegisterEnvsAdd(CLI::App& envs, const GlobalOptions& global) {
  CLI::App* add = envs.add_subcommand(
      "add", "Register an environment served by your own process (python -m xrl.env_server)");
  auto request = std::make_shared<v1::AddEnvRequest>();
  add->add_option("ID", *request->mutable_env_id(), "Environment id, e.g. MyEnv-v0")->required();
  add->add_option("--target", *request->mutable_target(),
                  "HOST:PORT of the environment server (allowed by xrld --allow-env-target)")
      ->required();
  add->add_option("--ppo-preset", *request->mutable_ppo_preset(),
                  "Built-in environment whose PPO preset training starts from");
  add->callback([&global, request] {
    EnvClient client = MakeEnvClient(global);
    absl::StatusOr<v1::AddEnvResponse> response = client.AddEnv(*request);
    ThrowIfError(response.status(), "envs add");
    const v1::EnvironmentSpec& e = response->environment();
    std::cout << "registered " << e.id() << " (" << e.source()
              << "): " << e.observation_names_size() << " observation values, "
              << (e.has_action_space()
                      ? std::to_string(e.action_space().low_size()) + " continuous action values"
                      : std::to_string(e.num_actions()) + " actions")
              << ", " << e.max_episode_steps() << " steps per episode\n";
  });
}

void RegisterEnvsRemove(CLI::App& envs, const GlobalOptions& global) {
  CLI::App* remove = envs.add_subcommand("remove", "Unregister an environment added by envs add");
  auto id = std::make_shared<std::string>();
  remove->add_option("ID", *id, "Environment id")->required();
  remove->callback([&global, id] {
    EnvClient client = MakeEnvClient(global);
    ThrowIfError(client.RemoveEnv(*id), "envs remove");
    std::cout << "removed " << *id << "\n";
  });
}

}  // namespace xrl::client
