// xrlctl submit collect: collect a dataset from a teacher.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/submit_common.h"

namespace xrl::client {

void RegisterSubmitCollect(CLI::App& submit, const GlobalOptions& global) {
  auto collect_args = std::make_shared<SubmitArgs>();
  CLI::App* collect = submit.add_subcommand("collect", "Collect a dataset from a teacher");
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
}

}  // namespace xrl::client
