#include "client/spec_builders.h"

#include <google/protobuf/descriptor.h>

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/enum_names.h"
#include "client/proto_json.h"

namespace xrl::client {
namespace {

// Reads `file` into `message`, prefixing errors with the flag that named it.
absl::Status ReadOptionsFile(const std::string& flag, const std::string& file,
                             google::protobuf::Message* message) {
  if (absl::Status s = ReadJsonFile(file, kMaxOptionsFileBytes, message); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(flag, " ", s.message()));
  }
  return absl::OkStatus();
}

// Sets the tune flags given on `spec`'s TuneOptions (a DistillSpec or a PipelineSpec); the
// message is created only when at least one is given.
template <typename Spec>
void SetTuneFlags(const std::optional<int64_t>& budget,
                  const std::optional<int32_t>& search_episodes,
                  const std::optional<uint64_t>& seed, const std::optional<int32_t>& grid,
                  Spec* spec) {
  if (budget.has_value()) spec->mutable_tune()->set_budget(*budget);
  if (search_episodes.has_value()) spec->mutable_tune()->set_search_episodes(*search_episodes);
  if (seed.has_value()) spec->mutable_tune()->set_seed(*seed);
  if (grid.has_value()) spec->mutable_tune()->set_exhaustive_grid(*grid);
}

// The flags that only some students or methods take, refused in the CLI's own terms before
// anything is sent (the server's check speaks of spec fields).
absl::Status CheckDistillFlagsFit(const DistillFlags& flags, v1::Student student,
                                  v1::Method method) {
  auto refuse = [](const std::string& flag, const std::string& fits) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " applies to ", fits, " only"));
  };
  const bool linear = student == v1::STUDENT_LOGREG || student == v1::STUDENT_LINEAR;
  if (flags.max_depth.has_value() && linear) {
    return refuse("--max-depth", "--student tree or oblique");
  }
  if (flags.max_split_features.has_value() && student != v1::STUDENT_OBLIQUE) {
    return refuse("--max-split-features", "--student oblique");
  }
  const bool rounds = method == v1::METHOD_DAGGER || method == v1::METHOD_VIPER;
  if (flags.iterations.has_value() && !rounds) {
    return refuse("--iterations", "--method dagger or viper");
  }
  if (flags.steps_per_iteration.has_value() && !rounds) {
    return refuse("--steps-per-iteration", "--method dagger or viper");
  }
  if (flags.q_estimator.has_value() && method != v1::METHOD_VIPER) {
    return refuse("--q-estimator", "--method viper");
  }
  if (method != v1::METHOD_TUNE) {
    const std::pair<bool, const char*> tune_flags[] = {
        {flags.budget.has_value(), "--budget"},
        {flags.search_episodes.has_value(), "--search-episodes"},
        {flags.tune_seed.has_value(), "--tune-seed"},
        {flags.exhaustive_grid.has_value(), "--exhaustive-grid"}};
    for (const auto& [given, flag] : tune_flags) {
      if (given) return refuse(flag, "--method tune");
    }
  } else if (linear || student == v1::STUDENT_OBLIQUE) {
    return absl::InvalidArgumentError(
        "--method tune tunes axis-aligned trees only: use --student tree");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<v1::TrainSpec> BuildTrainSpec(const TrainFlags& flags) {
  v1::TrainSpec spec;
  spec.set_env_id(flags.env_id);
  spec.set_seed(flags.seed);
  if (flags.timesteps.has_value()) spec.set_timesteps(*flags.timesteps);
  if (!flags.config_file.empty()) {
    if (absl::Status s = ReadOptionsFile("--config", flags.config_file, spec.mutable_config());
        !s.ok()) {
      return s;
    }
  }
  return spec;
}

absl::StatusOr<v1::DistillSpec> BuildDistillSpec(const DistillFlags& flags) {
  v1::DistillSpec spec;
  if (!flags.options_file.empty()) {
    // Read as a DistillSpec so the options keep their proto types, then refuse every field but
    // the option messages (the rest comes from the flags).
    if (absl::Status s = ReadOptionsFile("--options", flags.options_file, &spec); !s.ok()) {
      return s;
    }
    std::vector<const google::protobuf::FieldDescriptor*> set;
    spec.GetReflection()->ListFields(spec, &set);
    for (const google::protobuf::FieldDescriptor* field : set) {
      if (field->number() != v1::DistillSpec::kTreeFieldNumber &&
          field->number() != v1::DistillSpec::kLogregFieldNumber &&
          field->number() != v1::DistillSpec::kLinearFieldNumber &&
          field->number() != v1::DistillSpec::kDaggerFieldNumber &&
          field->number() != v1::DistillSpec::kTuneFieldNumber &&
          field->number() != v1::DistillSpec::kObliqueFieldNumber) {
        return absl::InvalidArgumentError(
            absl::StrCat("--options ", flags.options_file, ": ", field->name(),
                         ": not an option (allowed: tree, oblique, logreg, linear, dagger, tune)"));
      }
    }
  }
  spec.set_dataset(flags.dataset);
  absl::StatusOr<v1::Student> student = ParseStudent(flags.student);
  if (!student.ok()) return student.status();
  spec.set_student(*student);
  absl::StatusOr<v1::Method> method = ParseMethod(flags.method);
  if (!method.ok()) return method.status();
  spec.set_method(*method);
  if (absl::Status s = CheckDistillFlagsFit(flags, *student, *method); !s.ok()) return s;
  if (flags.max_depth.has_value()) {
    if (*student == v1::STUDENT_OBLIQUE) {
      spec.mutable_oblique()->set_max_depth(*flags.max_depth);
    } else {
      spec.mutable_tree()->set_max_depth(*flags.max_depth);
    }
  }
  if (flags.max_split_features.has_value()) {
    spec.mutable_oblique()->set_max_split_features(*flags.max_split_features);
  }
  if (flags.iterations.has_value()) spec.mutable_dagger()->set_iterations(*flags.iterations);
  if (flags.q_estimator.has_value()) {
    absl::StatusOr<v1::QEstimator> q = ParseQEstimator(*flags.q_estimator);
    if (!q.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--q-estimator: ", q.status().message()));
    }
    spec.mutable_dagger()->set_q_estimator(*q);
  }
  if (flags.steps_per_iteration.has_value()) {
    spec.mutable_dagger()->set_steps_per_iteration(*flags.steps_per_iteration);
  }
  SetTuneFlags(flags.budget, flags.search_episodes, flags.tune_seed, flags.exhaustive_grid, &spec);
  return spec;
}

const std::vector<std::string>& PaperEnvs() {
  static const auto* envs =
      new std::vector<std::string>{"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};
  return *envs;
}

const std::vector<std::string>& ContinuousEnvIds() {
  static const auto* envs = new std::vector<std::string>{"Pendulum-v1", "MountainCarContinuous-v0"};
  return *envs;
}

absl::StatusOr<v1::PipelineSpec> BuildPipelineSpec(const PipelineFlags& flags) {
  v1::PipelineSpec spec;
  for (const std::string& env : flags.envs) {
    if (env == "all" || env == "paper") {
      for (const std::string& e : PaperEnvs()) spec.add_env_ids(e);
    } else if (env == "continuous") {
      for (const std::string& e : ContinuousEnvIds()) spec.add_env_ids(e);
    } else {
      spec.add_env_ids(env);
    }
  }
  spec.set_seed(flags.seed);
  if (flags.timesteps.has_value()) spec.set_timesteps(*flags.timesteps);
  if (flags.steps.has_value()) spec.set_steps(*flags.steps);
  if (flags.episodes.has_value()) spec.set_episodes(*flags.episodes);
  std::vector<int32_t> depths = flags.depths;
  std::vector<std::string> methods = flags.methods;
  if (flags.frontier) {
    if (depths.empty()) depths = {1, 2, 3, 4, 5, 6};
    const bool continuous =
        std::any_of(spec.env_ids().begin(), spec.env_ids().end(), [](const std::string& e) {
          return std::find(ContinuousEnvIds().begin(), ContinuousEnvIds().end(), e) !=
                 ContinuousEnvIds().end();
        });
    if (methods.empty()) {
      methods = continuous ? std::vector<std::string>{"bc", "dagger"}
                           : std::vector<std::string>{"bc", "dagger", "viper"};
    }
  }
  for (int32_t d : depths) spec.add_depths(d);
  for (const std::string& name : methods) {
    absl::StatusOr<v1::Method> method = ParseMethod(name);
    if (!method.ok()) return method.status();
    spec.add_methods(*method);
  }
  if (flags.no_logreg) spec.set_logreg(false);
  SetTuneFlags(flags.tune_budget, flags.tune_search_episodes, flags.tune_seed,
               flags.exhaustive_grid, &spec);
  if (flags.q_estimator.has_value()) {
    absl::StatusOr<v1::QEstimator> q = ParseQEstimator(*flags.q_estimator);
    if (!q.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--q-estimator: ", q.status().message()));
    }
    spec.set_q_estimator(*q);
  }
  for (const std::string& t : flags.teachers) spec.add_teachers(t);
  spec.set_command(PipelineCommandLine(flags));
  return spec;
}

std::string PipelineCommandLine(const PipelineFlags& flags) {
  std::string cmd = "xrlctl pipeline";
  if (!flags.envs.empty()) absl::StrAppend(&cmd, " --env ", absl::StrJoin(flags.envs, ","));
  if (flags.seed != 0) absl::StrAppend(&cmd, " --seed ", flags.seed);
  if (flags.timesteps.has_value()) absl::StrAppend(&cmd, " --timesteps ", *flags.timesteps);
  if (flags.steps.has_value()) absl::StrAppend(&cmd, " --steps ", *flags.steps);
  if (flags.episodes.has_value()) absl::StrAppend(&cmd, " --episodes ", *flags.episodes);
  if (flags.frontier) absl::StrAppend(&cmd, " --frontier");
  if (!flags.depths.empty()) absl::StrAppend(&cmd, " --depths ", absl::StrJoin(flags.depths, ","));
  if (!flags.methods.empty()) {
    absl::StrAppend(&cmd, " --methods ", absl::StrJoin(flags.methods, ","));
  }
  if (flags.no_logreg) absl::StrAppend(&cmd, " --no-logreg");
  for (const std::string& t : flags.teachers) absl::StrAppend(&cmd, " --teacher ", t);
  if (flags.tune_budget.has_value()) absl::StrAppend(&cmd, " --tune-budget ", *flags.tune_budget);
  if (flags.tune_search_episodes.has_value()) {
    absl::StrAppend(&cmd, " --tune-search-episodes ", *flags.tune_search_episodes);
  }
  if (flags.tune_seed.has_value()) absl::StrAppend(&cmd, " --tune-seed ", *flags.tune_seed);
  if (flags.exhaustive_grid.has_value()) {
    absl::StrAppend(&cmd, " --exhaustive-grid ", *flags.exhaustive_grid);
  }
  if (flags.q_estimator.has_value()) absl::StrAppend(&cmd, " --q-estimator ", *flags.q_estimator);
  return cmd;
}

}  // namespace xrl::client
