#include "server/job_runners.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "core/data/collector.h"
#include "core/data/dataset_io.h"
#include "core/eval/evaluate.h"
#include "core/eval/fidelity.h"
#include "core/explain/tree_export.h"
#include "core/imitation/dagger.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"
#include "core/students/policy_file.h"
#include "server/pipeline_runner.h"
#include "server/spec_fields.h"

namespace xrl::server {
namespace {

// A SUCCEEDED job of one of `kinds`, named by spec[field].
absl::StatusOr<JobRecord> Reference(const nlohmann::json& spec, const std::string& field,
                                    std::initializer_list<const char*> kinds,
                                    const JobLookup& lookup) {
  if (!spec.contains(field) || !spec[field].is_string()) {
    return FieldError(field, "required: the id of an earlier job");
  }
  absl::StatusOr<JobRecord> job = lookup(spec[field].get<std::string>());
  if (!job.ok())
    return absl::Status(job.status().code(), absl::StrCat(field, ": ", job.status().message()));
  bool kind_ok = false;
  std::string wanted;
  for (const char* k : kinds) {
    kind_ok = kind_ok || job->kind == k;
    absl::StrAppend(&wanted, wanted.empty() ? "" : " or ", k);
  }
  if (!kind_ok) {
    return FieldError(field, absl::StrCat("job ", job->id, " is a ", job->kind, " job; a ", wanted,
                                          " job is needed"));
  }
  if (job->state != JobState::kSucceeded) {
    return absl::FailedPreconditionError(absl::StrCat(
        field, ": job ", job->id, " is ", JobStateName(job->state), "; it must have SUCCEEDED"));
  }
  return job;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

absl::StatusOr<rl::PpoConfig> TrainConfig(const nlohmann::json& spec) {
  absl::StatusOr<rl::PpoConfig> config = rl::PpoPreset(spec.value("env_id", ""));
  if (!config.ok()) return FieldError("env_id", std::string(config.status().message()));
  if (spec.contains("config")) {
    if (absl::Status s = rl::ApplyJson(spec["config"], &*config); !s.ok()) {
      return FieldError("config", std::string(s.message()));
    }
  }
  config->seed = spec.value("seed", uint64_t{0});
  if (spec.value("timesteps", int64_t{0}) > 0) config->total_timesteps = spec["timesteps"];
  if (absl::Status s = config->Validate(); !s.ok())
    return FieldError("config", std::string(s.message()));
  return config;
}

}  // namespace

absl::StatusOr<nlohmann::json> NormalizeSpec(const std::string& kind, const nlohmann::json& spec,
                                             const JobLookup& lookup) {
  nlohmann::json out = spec.is_null() ? nlohmann::json::object() : spec;
  if (kind == "train") {
    if (absl::Status s = AllowOnly(out, {"env_id", "seed", "timesteps", "config"}); !s.ok())
      return s;
    if (!out.contains("env_id") || !out["env_id"].is_string())
      return FieldError("env_id", "required");
    if (out.contains("seed")) {
      const nlohmann::json& v = out["seed"];
      if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) {
        return FieldError("seed", "must be an integer in 0..2^64-1");
      }
      out["seed"] = v.get<uint64_t>();
    } else {
      out["seed"] = uint64_t{0};
    }
    absl::StatusOr<int64_t> steps = IntField(out, "timesteps", 0, 0, 1000000000);
    if (!steps.ok()) return steps.status();
    out["timesteps"] = *steps;
    if (!out.contains("config")) out["config"] = nlohmann::json::object();
    absl::StatusOr<rl::PpoConfig> config = TrainConfig(out);
    if (!config.ok()) return config.status();
    return out;
  }
  if (kind == "collect") {
    if (absl::Status s = AllowOnly(out, {"teacher", "steps", "seed"}); !s.ok()) return s;
    absl::StatusOr<JobRecord> teacher = Reference(out, "teacher", {"train"}, lookup);
    if (!teacher.ok()) return teacher.status();
    absl::StatusOr<int64_t> steps = IntField(out, "steps", 10000, 1, 10000000);
    if (!steps.ok()) return steps.status();
    absl::StatusOr<int64_t> seed = IntField(out, "seed", 20000, 0, INT64_MAX);
    if (!seed.ok()) return seed.status();
    out["steps"] = *steps;
    out["seed"] = *seed;
    out["env_id"] = teacher->spec["env_id"];
    return out;
  }
  if (kind == "distill") {
    if (absl::Status s =
            AllowOnly(out, {"dataset", "student", "tree", "logreg", "method", "dagger"});
        !s.ok())
      return s;
    absl::StatusOr<JobRecord> dataset = Reference(out, "dataset", {"collect", "upload"}, lookup);
    if (!dataset.ok()) return dataset.status();
    const std::string student = out.value("student", "");
    if (student != "tree" && student != "logreg") {
      return FieldError("student", "must be 'tree' or 'logreg'");
    }
    if (!out.contains("method")) out["method"] = "bc";
    const nlohmann::json method = out["method"];
    if (method != "bc" && method != "dagger" && method != "viper") {
      return FieldError("method", "must be 'bc', 'dagger' or 'viper'");
    }
    if (method == "bc") {
      if (out.contains("dagger")) return FieldError("dagger", "only for method dagger or viper");
    } else {
      if (dataset->kind != "collect") {
        return FieldError("method", absl::StrCat(method.get<std::string>(),
                                                 " needs a dataset collected from a teacher (a "
                                                 "collect job), not an upload"));
      }
      // Defaults make round 0 the collect job's own dataset; gamma defaults to the teacher's.
      imitation::DaggerOptions dagger;
      dagger.steps_per_iteration = dataset->spec["steps"];
      dagger.rollout_seed = dataset->spec["seed"];
      const nlohmann::json given = out.value("dagger", nlohmann::json::object());
      if (absl::Status s = imitation::ApplyJson(given, &dagger);
          !s.ok() || !(s = dagger.Validate()).ok()) {
        return FieldError("dagger", std::string(s.message()));
      }
      if (given.contains("viper")) {
        return FieldError("dagger", "viper: set by method ('viper'), not here");
      }
      dagger.viper = method == "viper";
      nlohmann::json normalized = imitation::ToJson(dagger);
      if (!given.contains("gamma")) normalized["gamma"] = nullptr;
      out["dagger"] = normalized;
    }
    students::CartOptions tree;
    if (absl::Status s = students::ApplyJson(out.value("tree", nlohmann::json::object()), &tree);
        !s.ok() || !(s = tree.Validate()).ok()) {
      return FieldError("tree", std::string(s.message()));
    }
    students::LogRegOptions logreg;
    if (absl::Status s =
            students::ApplyJson(out.value("logreg", nlohmann::json::object()), &logreg);
        !s.ok() || !(s = logreg.Validate()).ok()) {
      return FieldError("logreg", std::string(s.message()));
    }
    out["tree"] = students::ToJson(tree);
    out["logreg"] = students::ToJson(logreg);
    out["env_id"] = dataset->spec["env_id"];
    if (dataset->spec.contains("teacher")) out["teacher"] = dataset->spec["teacher"];
    return out;
  }
  if (kind == "evaluate") {
    if (absl::Status s = AllowOnly(out, {"policy", "episodes", "seed"}); !s.ok()) return s;
    absl::StatusOr<JobRecord> policy = Reference(out, "policy", {"train", "distill"}, lookup);
    if (!policy.ok()) return policy.status();
    absl::StatusOr<int64_t> episodes = IntField(out, "episodes", 100, 1, 100000);
    if (!episodes.ok()) return episodes.status();
    absl::StatusOr<int64_t> seed = IntField(out, "seed", 10000, 0, INT64_MAX);
    if (!seed.ok()) return seed.status();
    out["episodes"] = *episodes;
    out["seed"] = *seed;
    out["env_id"] = policy->spec["env_id"];
    if (policy->kind == "distill" && policy->spec.contains("teacher")) {
      out["teacher"] = policy->spec["teacher"];
    }
    return out;
  }
  if (kind == "pipeline") return NormalizePipelineSpec(out);
  return absl::InvalidArgumentError(
      absl::StrCat("kind: unknown job kind '", kind,
                   "'; known kinds: train, collect, distill, evaluate, pipeline"));
}

std::map<std::string, JobRunner> MakeJobRunners(const ArtifactStore* artifacts) {
  std::map<std::string, JobRunner> runners;
  runners["train"] = [artifacts](const JobRecord& job,
                                 JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
    absl::StatusOr<rl::PpoConfig> config = TrainConfig(job.spec);
    if (!config.ok()) return config.status();
    absl::StatusOr<rl::TrainResult> trained = rl::TrainPpo(
        *config,
        [&](const rl::TrainProgress& p) {
          ctx.report(static_cast<double>(p.timesteps) / p.total_timesteps,
                     {{"timesteps", p.timesteps},
                      {"total_timesteps", p.total_timesteps},
                      {"mean_return", p.mean_return},
                      {"episodes", p.episodes},
                      {"steps_per_second", p.steps_per_second}});
        },
        &ctx.cancel);
    if (!trained.ok()) return trained.status();
    if (absl::Status s = artifacts->Write(job.id, trained->teacher.ToJson()); !s.ok()) return s;
    nlohmann::json curve = nlohmann::json::array();
    for (const rl::TrainProgress& p : trained->curve) {
      curve.push_back({{"timesteps", p.timesteps}, {"mean_return", p.mean_return}});
    }
    const rl::TrainProgress& last = trained->curve.back();
    return nlohmann::json{{"teacher", job.id},
                          {"env_id", config->env_id},
                          {"timesteps", last.timesteps},
                          {"wall_seconds", trained->wall_seconds},
                          {"mean_return", last.mean_return},
                          {"selected_timesteps", trained->selected_timesteps},
                          {"curve", curve}};
  };
  runners["collect"] = [artifacts](const JobRecord& job,
                                   JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
    absl::StatusOr<nlohmann::json> saved = artifacts->Read(job.spec["teacher"]);
    if (!saved.ok()) return saved.status();
    absl::StatusOr<std::unique_ptr<rl::Policy>> teacher = students::PolicyFromJson(*saved);
    if (!teacher.ok()) return teacher.status();
    absl::StatusOr<data::Dataset> d = data::Collect(
        **teacher, {job.spec["steps"].get<int>(), job.spec["seed"].get<uint64_t>()}, &ctx.cancel);
    if (!d.ok()) return d.status();
    if (absl::Status s = artifacts->Write(job.id, data::DatasetToJson(*d)); !s.ok()) return s;
    return nlohmann::json{{"dataset", job.id},
                          {"rows", d->size()},
                          {"episodes", d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1},
                          {"class_counts", d->ClassCounts()}};
  };
  runners["distill"] = [artifacts](const JobRecord& job,
                                   JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
    absl::StatusOr<nlohmann::json> saved = artifacts->Read(job.spec["dataset"]);
    if (!saved.ok()) return saved.status();
    absl::StatusOr<data::Dataset> d = data::DatasetFromJson(*saved);
    if (!d.ok()) return d.status();
    const std::string method = job.spec.value("method", "bc");
    std::unique_ptr<rl::Policy> teacher;
    imitation::DaggerOptions dagger;
    if (method != "bc") {
      absl::StatusOr<nlohmann::json> t = artifacts->Read(job.spec["teacher"]);
      if (!t.ok()) return t.status();
      absl::StatusOr<std::unique_ptr<rl::Policy>> loaded = students::PolicyFromJson(*t);
      if (!loaded.ok()) return loaded.status();
      teacher = *std::move(loaded);
      nlohmann::json options = job.spec["dagger"];
      if (options["gamma"].is_null()) {
        options["gamma"] = t->contains("config") ? (*t)["config"].value("gamma", 0.99) : 0.99;
      }
      if (absl::Status s = imitation::ApplyJson(options, &dagger); !s.ok()) return s;
    }
    nlohmann::json result = {
        {"model", job.id}, {"student", job.spec["student"]}, {"method", method}};
    // Fits with `fit` (behaviour cloning) or through DAgger/VIPER rounds of it.
    auto distil =
        [&]<typename Model>(const imitation::StudentFitter<Model>& fit) -> absl::StatusOr<Model> {
      if (method == "bc") return fit(*d, {});
      absl::StatusOr<imitation::DaggerResult<Model>> r = imitation::RunDagger<Model>(
          *teacher, fit, dagger, &ctx.cancel, [&](const imitation::DaggerRound& round) {
            ctx.report(static_cast<double>(round.iteration + 1) / dagger.iterations,
                       {{"iteration", round.iteration},
                        {"iterations", dagger.iterations},
                        {"rows", round.rows},
                        {"eval_mean_return", round.eval_mean_return}});
          });
      if (!r.ok()) return r.status();
      nlohmann::json rounds = nlohmann::json::array();
      for (const imitation::DaggerRound& round : r->rounds) rounds.push_back(ToJson(round));
      result["rounds"] = rounds;
      result["best_iteration"] = r->best_iteration;
      result["aggregated_rows"] = r->dataset.size();
      return *std::move(r->best);
    };
    const auto fit_start = std::chrono::steady_clock::now();
    std::unique_ptr<rl::Policy> owned;
    if (job.spec["student"] == "tree") {
      students::CartOptions options;
      if (absl::Status s = students::ApplyJson(job.spec["tree"], &options); !s.ok()) return s;
      absl::StatusOr<students::DecisionTree> tree =
          distil(imitation::StudentFitter<students::DecisionTree>(
              [&](const data::Dataset& data, std::span<const double> w) {
                return students::FitCart(data, options, w);
              }));
      if (!tree.ok()) return tree.status();
      result["fit_seconds"] = SecondsSince(fit_start);
      if (absl::Status s = artifacts->Write(job.id, tree->ToJson()); !s.ok()) return s;
      result["n_leaves"] = tree->num_leaves();
      result["depth"] = tree->depth();
      result["feature_importances"] = tree->FeatureImportances();
      result["rules"] = explain::TreeRulesJson(*tree);
      owned = std::make_unique<students::DecisionTree>(*std::move(tree));
    } else {
      students::LogRegOptions options;
      if (absl::Status s = students::ApplyJson(job.spec["logreg"], &options); !s.ok()) return s;
      absl::StatusOr<students::LogisticRegression> model =
          distil(imitation::StudentFitter<students::LogisticRegression>(
              [&](const data::Dataset& data, std::span<const double> w) {
                return students::FitLogisticRegression(data, options, w);
              }));
      if (!model.ok()) return model.status();
      result["fit_seconds"] = SecondsSince(fit_start);
      if (absl::Status s = artifacts->Write(job.id, model->ToJson()); !s.ok()) return s;
      result["feature_importances"] = model->FeatureImportances();
      result["coefficients"] = model->ToJson()["coef"];
      owned = std::make_unique<students::LogisticRegression>(*std::move(model));
    }
    // Agreement with the teacher's labels on the collected dataset (for DAgger and VIPER too,
    // though they trained on more).
    absl::StatusOr<double> accuracy = eval::DatasetAgreement(*owned, *d);
    if (!accuracy.ok()) return accuracy.status();
    result["train_accuracy"] = *accuracy;
    return result;
  };
  runners["evaluate"] = [artifacts](const JobRecord& job,
                                    JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
    absl::StatusOr<nlohmann::json> saved = artifacts->Read(job.spec["policy"]);
    if (!saved.ok()) return saved.status();
    absl::StatusOr<std::unique_ptr<rl::Policy>> policy = students::PolicyFromJson(*saved);
    if (!policy.ok()) return policy.status();
    const eval::EvalConfig config{job.spec["episodes"].get<int>(),
                                  job.spec["seed"].get<uint64_t>()};
    std::unique_ptr<rl::Policy> teacher;
    if (job.spec.contains("teacher")) {
      absl::StatusOr<nlohmann::json> t = artifacts->Read(job.spec["teacher"]);
      if (!t.ok()) return t.status();
      absl::StatusOr<std::unique_ptr<rl::Policy>> loaded = students::PolicyFromJson(*t);
      if (!loaded.ok()) return loaded.status();
      teacher = *std::move(loaded);
    }
    nlohmann::json result;
    absl::StatusOr<eval::EvalResult> e;
    if (teacher != nullptr) {
      absl::StatusOr<eval::OnPolicyFidelity> f =
          eval::StudentStateAgreement(**policy, *teacher, config, &ctx.cancel);
      if (!f.ok()) return f.status();
      result["fidelity"] = f->agreement;
      e = f->student_returns;
    } else {
      e = eval::Evaluate(**policy, config, &ctx.cancel);
    }
    if (!e.ok()) return e.status();
    result.update({{"mean_return", e->mean},
                   {"std_return", e->std},
                   {"min_return", e->min},
                   {"max_return", e->max},
                   {"returns", e->returns},
                   {"lengths", e->lengths},
                   {"solved", e->solved},
                   {"reward_threshold", e->reward_threshold},
                   {"episodes", config.episodes}});
    return result;
  };
  return runners;
}

}  // namespace xrl::server
