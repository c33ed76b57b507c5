// xrlctl submit distill: fit a student to a dataset.
#include <memory>
#include <nlohmann/json.hpp>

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
  auto method = std::make_shared<std::string>("bc");
  auto iterations = std::make_shared<int>(0);
  auto steps = std::make_shared<int>(0);
  distill
      ->add_option("--method", *method,
                   "bc (behaviour cloning), dagger, or viper (DAgger weighted by how much the "
                   "action matters)")
      ->check(CLI::IsMember({"bc", "dagger", "viper"}))
      ->capture_default_str();
  distill->add_option("--iterations", *iterations, "DAgger/VIPER rounds 1..100 (default 10)")
      ->check(CLI::Range(1, 100));
  distill
      ->add_option("--steps-per-iteration", *steps,
                   "DAgger/VIPER steps per round (default: the dataset's size)")
      ->check(CLI::Range(1, 1000000));
  AddWaitFlags(distill, distill_args.get());
  distill->callback([&global, distill_args, depth, method, iterations, steps] {
    v1::DistillSpec* spec = distill_args->request.mutable_distill();
    spec->set_dataset(distill_args->reference);
    spec->set_student(distill_args->student);
    spec->set_method(*method);
    if (depth->count() > 0) spec->set_max_depth(distill_args->max_depth);
    nlohmann::json dagger = nlohmann::json::object();
    if (*iterations > 0) dagger["iterations"] = *iterations;
    if (*steps > 0) dagger["steps_per_iteration"] = *steps;
    if (!dagger.empty()) spec->set_options_json(nlohmann::json{{"dagger", dagger}}.dump());
    SubmitAndReport(global, *distill_args);
  });
}

}  // namespace xrl::client
