// xrlctl submit collect: collect a dataset from a teacher.
#include <memory>

#include "client/commands.h"
#include "client/seed_flag.h"
#include "client/submit_common.h"

namespace xrl::client {
namespace {

struct CollectArgs {
  std::string teacher;
  int32_t steps = 0;
  uint64_t seed = 0;
  WaitFlags wait;
};

}  // namespace

void RegisterSubmitCollect(CLI::App& submit, const GlobalOptions& global) {
  auto args = std::make_shared<CollectArgs>();
  CLI::App* collect = submit.add_subcommand("collect", "Collect a dataset from a teacher");
  collect->add_option("--teacher", args->teacher, "Id of a train or import job")->required();
  CLI::Option* steps =
      collect->add_option("--steps", args->steps, "Steps to record, 1..1e7 (default 10000)")
          ->check(CLI::Range(1, 10000000));
  CLI::Option* seed =
      AddSeedFlag(collect, &args->seed, "Episode k is reset with seed + k (default 20000)");
  AddWaitFlags(collect, &args->wait);
  collect->callback([&global, args, steps, seed] {
    v1::JobSpec job;
    v1::CollectSpec* spec = job.mutable_collect();
    spec->set_teacher(args->teacher);
    if (steps->count() > 0) spec->set_steps(args->steps);
    if (seed->count() > 0) spec->set_seed(args->seed);
    SubmitAndReport(global, job, args->wait);
  });
}

}  // namespace xrl::client
