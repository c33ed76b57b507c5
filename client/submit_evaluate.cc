// xrlctl submit evaluate: evaluate a teacher or student.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/submit_common.h"

namespace xrl::client {

void RegisterSubmitEvaluate(CLI::App& submit, const GlobalOptions& global) {
  auto evaluate_args = std::make_shared<SubmitArgs>();
  CLI::App* evaluate = submit.add_subcommand("evaluate", "Evaluate a teacher or student");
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
