// xrlctl submit evaluate: evaluate a teacher or student.
#include <memory>

#include "client/commands.h"
#include "client/seed_flag.h"
#include "client/submit_common.h"

namespace xrl::client {
namespace {

struct EvaluateArgs {
  std::string policy;
  int32_t episodes = 0;
  uint64_t seed = 0;
  WaitFlags wait;
};

}  // namespace

void RegisterSubmitEvaluate(CLI::App& submit, const GlobalOptions& global) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* evaluate = submit.add_subcommand("evaluate", "Evaluate a teacher or student");
  evaluate->add_option("--policy", args->policy, "Id of a train, import or distill job")
      ->required();
  CLI::Option* episodes =
      evaluate->add_option("--episodes", args->episodes, "Episodes, 1..100000 (default 100)")
          ->check(CLI::Range(1, 100000));
  CLI::Option* seed =
      AddSeedFlag(evaluate, &args->seed, "Episode i is reset with seed + i (default 10000)");
  AddWaitFlags(evaluate, &args->wait);
  evaluate->callback([&global, args, episodes, seed] {
    v1::JobSpec job;
    v1::EvaluateSpec* spec = job.mutable_evaluate();
    spec->set_policy(args->policy);
    if (episodes->count() > 0) spec->set_episodes(args->episodes);
    if (seed->count() > 0) spec->set_seed(args->seed);
    SubmitAndReport(global, job, args->wait);
  });
}

}  // namespace xrl::client
