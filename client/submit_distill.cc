// xrlctl submit distill: fit a student to a dataset.
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/submit_common.h"

namespace xrl::client {

void RegisterSubmitDistill(CLI::App& submit, const GlobalOptions& global) {
  auto distill_args = std::make_shared<SubmitArgs>();
  CLI::App* distill = submit.add_subcommand("distill", "Fit a student to a dataset");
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
}

}  // namespace xrl::client
