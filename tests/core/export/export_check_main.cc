// Test helper for tests/core/export/onnx_c_independent_test.py: fits a student with xrl and
// writes it in every form, and labels observations with xrl's own Act().
//
//   xrl_export_check fit ENV STUDENT DATASET_CSV|- OUT_DIR
//     STUDENT: tree-d<1..8>, logreg or logreg-std (standardised). DATASET_CSV "-": 10,000 steps
//     of a hand-written controller (for environments without a reference dataset). Writes
//     OUT_DIR/model.json (the xrl artifact), model.onnx, model.c (xrl_policy_check) and
//     dataset.csv (the training data).
//   xrl_export_check import-onnx MODEL_ONNX ENV OUTPUT_KIND OBS_NORM_JSON|- OUT_JSON [OUTPUT]
//     Imports an ONNX policy as a teacher (OUTPUT_KIND auto|logits|probabilities|action; "-": no
//     observation normaliser; OUTPUT: the graph output, default the first) and writes its saved
//     form (a continuous-action ENV's teacher is an OnnxContinuousPolicy).
//   xrl_export_check run-onnx MODEL_ONNX OBS_DIM OUTPUT|- OBS_FILE
//     Evaluates graph output OUTPUT ("-": the first) with xrl's interpreter on each observation
//     line; prints the output's values (%.9g, one observation a line).
//   xrl_export_check label MODEL_JSON OBS_FILE
//     MODEL_JSON: any saved policy (ONNX teachers too). OBS_FILE: one observation a line,
//     whitespace-separated float32 decimals (read exactly with strtof). Prints xrl's action per
//     line (continuous-action policies: the clipped action's values, %.9g).
// Exit code 0 ok, 1 failure (message on stderr), 2 usage.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/data/collector.h"
#include "core/data/dataset_io.h"
#include "core/envs/registry.h"
#include "core/export/c_export.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_export.h"
#include "core/export/onnx_graph.h"
#include "core/export/onnx_policy.h"
#include "core/export/saved_policy.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"
#include "core/students/policy_file.h"
#include "core/util/file_io.h"

namespace {

using xrl::data::Dataset;

// Acrobot: torque in the direction of the first joint's angular velocity, damped by the second's;
// MountainCar: push along the velocity; CartPole: push towards where the pole falls.
class Controller final : public xrl::rl::Policy {
 public:
  explicit Controller(std::string env_id, int obs_dim, int num_actions)
      : env_id_(std::move(env_id)), obs_dim_(obs_dim), num_actions_(num_actions) {}
  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return num_actions_; }
  int Act(std::span<const float> o) const override {
    if (env_id_ == "Acrobot-v1") {
      const float s = o[4] - 0.3f * o[5];
      return s > 0.05f ? 2 : (s < -0.05f ? 0 : 1);
    }
    if (env_id_ == "MountainCar-v0") return o[1] > 0.0f ? 2 : 0;
    return o[2] + 0.5f * o[3] > 0.0f ? 1 : 0;
  }

 private:
  std::string env_id_;
  int obs_dim_;
  int num_actions_;
};

int Fail(const absl::Status& s, const std::string& what) {
  std::cerr << "xrl_export_check: " << what << ": " << s << "\n";
  return 1;
}

absl::StatusOr<Dataset> LoadData(const std::string& env_id, const std::string& csv) {
  if (csv != "-") return xrl::data::ReadCsv(csv, env_id);
  // A throwaway spec-sized controller: the dimensions come from a reference-free collection.
  absl::StatusOr<std::unique_ptr<xrl::envs::Env>> env = xrl::envs::MakeEnv(env_id);
  if (!env.ok()) return env.status();
  const Controller controller(env_id, (*env)->spec().obs_dim(), (*env)->spec().num_actions());
  return xrl::data::Collect(controller, {.steps = 10000, .seed = 20000});
}

int Fit(const std::string& env_id, const std::string& student, const std::string& csv,
        const std::string& out_dir) {
  absl::StatusOr<Dataset> data = LoadData(env_id, csv);
  if (!data.ok()) return Fail(data.status(), "dataset");
  nlohmann::json artifact;
  std::string onnx_bytes, c_text;
  if (student.rfind("tree-d", 0) == 0) {
    xrl::students::CartOptions options;
    options.max_depth = std::atoi(student.c_str() + 6);
    absl::StatusOr<xrl::students::DecisionTree> tree = xrl::students::FitCart(*data, options);
    if (!tree.ok()) return Fail(tree.status(), "fit");
    artifact = tree->ToJson();
    absl::StatusOr<std::string> onnx = xrl::exports::TreeToOnnx(*tree);
    absl::StatusOr<std::string> c = xrl::exports::TreeToC(*tree, "check");
    if (!onnx.ok() || !c.ok()) return Fail(onnx.ok() ? c.status() : onnx.status(), "export");
    onnx_bytes = *onnx;
    c_text = *c;
  } else if (student == "logreg" || student == "logreg-std") {
    absl::StatusOr<xrl::students::LogisticRegression> model =
        xrl::students::FitLogisticRegression(*data, {.standardize = student == "logreg-std"});
    if (!model.ok()) return Fail(model.status(), "fit");
    artifact = model->ToJson();
    absl::StatusOr<std::string> onnx = xrl::exports::LogRegToOnnx(*model);
    absl::StatusOr<std::string> c = xrl::exports::LogRegToC(*model, "check");
    if (!onnx.ok() || !c.ok()) return Fail(onnx.ok() ? c.status() : onnx.status(), "export");
    onnx_bytes = *onnx;
    c_text = *c;
  } else {
    std::cerr << "xrl_export_check: unknown student " << student << "\n";
    return 2;
  }
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"model.json", artifact.dump(1)},
           {"model.onnx", onnx_bytes},
           {"model.c", c_text},
           {"dataset.csv", xrl::data::FormatCsv(*data)}}) {
    if (absl::Status s = xrl::util::WriteFileAtomically(out_dir + "/" + name, content); !s.ok()) {
      return Fail(s, name);
    }
  }
  return 0;
}

// The observations of OBS_FILE (one a line, whitespace-separated float32 decimals read exactly
// with strtof), each of `dim` values.
absl::StatusOr<std::vector<std::vector<float>>> ReadObservations(const std::string& path, int dim) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(path + ": cannot open");
  std::vector<std::vector<float>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<float> obs;
    std::istringstream fields(line);
    std::string field;
    while (fields >> field) obs.push_back(std::strtof(field.c_str(), nullptr));
    if (static_cast<int>(obs.size()) != dim) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " line ", rows.size() + 1, ": wrong number of values"));
    }
    rows.push_back(std::move(obs));
  }
  return rows;
}

int RunOnnx(const std::string& onnx_path, const std::string& dim_text, const std::string& output,
            const std::string& obs_path) {
  absl::StatusOr<std::string> bytes = xrl::util::ReadFile(onnx_path);
  if (!bytes.ok()) return Fail(bytes.status(), onnx_path);
  onnx::ModelProto model;
  if (!model.ParseFromString(*bytes)) {
    return Fail(absl::InvalidArgumentError("not an ONNX model"), onnx_path);
  }
  const int dim = std::atoi(dim_text.c_str());
  absl::StatusOr<xrl::exports::OnnxGraph> graph = xrl::exports::OnnxGraph::Compile(
      model, dim, {.output = output == "-" ? "" : output, .scores_behind_argmax = false});
  if (!graph.ok()) return Fail(graph.status(), onnx_path);
  absl::StatusOr<std::vector<std::vector<float>>> rows = ReadObservations(obs_path, dim);
  if (!rows.ok()) return Fail(rows.status(), obs_path);
  std::vector<float> y(static_cast<size_t>(graph->output_size()));
  std::string out;
  char buf[32];
  for (const std::vector<float>& obs : *rows) {
    if (absl::Status s = graph->Run(obs, y); !s.ok()) return Fail(s, onnx_path);
    for (size_t k = 0; k < y.size(); ++k) {
      std::snprintf(buf, sizeof(buf), k == 0 ? "%.9g" : " %.9g", static_cast<double>(y[k]));
      out += buf;
    }
    out += "\n";
  }
  std::cout << out;
  return 0;
}

int ImportOnnx(const std::string& onnx_path, const std::string& env_id, const std::string& kind,
               const std::string& norm_path, const std::string& out_path,
               const std::string& output) {
  absl::StatusOr<std::string> bytes = xrl::util::ReadFile(onnx_path);
  if (!bytes.ok()) return Fail(bytes.status(), onnx_path);
  absl::StatusOr<const xrl::envs::EnvSpec*> env = xrl::envs::FindEnv(env_id);
  if (!env.ok()) return Fail(env.status(), "env");
  xrl::exports::OnnxPolicyOptions options;
  options.output = output;
  absl::StatusOr<xrl::exports::OnnxOutputKind> k = xrl::exports::ParseOnnxOutputKind(kind);
  if (!k.ok()) return Fail(k.status(), "output kind");
  options.output_kind = *k;
  if (norm_path != "-") {
    absl::StatusOr<std::string> text = xrl::util::ReadFile(norm_path);
    if (!text.ok()) return Fail(text.status(), norm_path);
    const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    absl::StatusOr<xrl::exports::VecNormalize> norm = xrl::exports::VecNormalize::FromJson(j);
    if (!norm.ok()) return Fail(norm.status(), norm_path);
    options.obs_norm = *std::move(norm);
  }
  // A continuous-action environment's teacher is an OnnxContinuousPolicy.
  absl::StatusOr<nlohmann::json> saved;
  if ((*env)->continuous_actions()) {
    absl::StatusOr<xrl::exports::OnnxContinuousPolicy> policy =
        xrl::exports::OnnxContinuousPolicy::FromBytes(*bytes, **env, std::move(options));
    saved = policy.ok() ? absl::StatusOr<nlohmann::json>(policy->ToJson()) : policy.status();
  } else {
    absl::StatusOr<xrl::exports::OnnxPolicy> policy =
        xrl::exports::OnnxPolicy::FromBytes(*bytes, **env, std::move(options));
    saved = policy.ok() ? absl::StatusOr<nlohmann::json>(policy->ToJson()) : policy.status();
  }
  if (!saved.ok()) return Fail(saved.status(), onnx_path);
  if (absl::Status s = xrl::util::WriteFileAtomically(out_path, saved->dump()); !s.ok()) {
    return Fail(s, out_path);
  }
  return 0;
}

int LabelContinuous(const xrl::rl::ContinuousPolicy& policy, const std::string& obs_path) {
  absl::StatusOr<std::vector<std::vector<float>>> rows =
      ReadObservations(obs_path, policy.obs_dim());
  if (!rows.ok()) return Fail(rows.status(), obs_path);
  std::vector<float> action(static_cast<size_t>(policy.action_dim()));
  std::string out;
  char buf[32];
  for (const std::vector<float>& obs : *rows) {
    policy.Act(obs, action);
    for (size_t k = 0; k < action.size(); ++k) {
      std::snprintf(buf, sizeof(buf), k == 0 ? "%.9g" : " %.9g", static_cast<double>(action[k]));
      out += buf;
    }
    out += "\n";
  }
  std::cout << out;
  return 0;
}

int Label(const std::string& model_path, const std::string& obs_path) {
  absl::StatusOr<std::string> text = xrl::util::ReadFile(model_path);
  if (!text.ok()) return Fail(text.status(), model_path);
  const nlohmann::json saved = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  absl::StatusOr<std::unique_ptr<xrl::rl::Policy>> policy =
      xrl::exports::SavedPolicyFromJson(saved);
  if (!policy.ok()) {
    // A continuous-action policy: its (clipped) actions, one line per observation.
    absl::StatusOr<std::unique_ptr<xrl::rl::ContinuousPolicy>> continuous =
        xrl::exports::SavedPolicyFromJson<xrl::rl::Box>(saved);
    if (continuous.ok()) return LabelContinuous(**continuous, obs_path);
    return Fail(policy.status(), model_path);
  }
  std::ifstream in(obs_path);
  if (!in) return Fail(absl::NotFoundError("cannot open"), obs_path);
  std::string line;
  std::vector<float> obs;
  std::ostringstream out;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    obs.clear();
    std::istringstream fields(line);
    std::string field;
    while (fields >> field) obs.push_back(std::strtof(field.c_str(), nullptr));
    if (static_cast<int>(obs.size()) != (*policy)->obs_dim()) {
      return Fail(absl::InvalidArgumentError("wrong number of values"),
                  obs_path + " line " + std::to_string(line_no));
    }
    out << (*policy)->Act(obs) << "\n";
  }
  std::cout << out.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 5 && args[0] == "fit") return Fit(args[1], args[2], args[3], args[4]);
  if (args.size() == 3 && args[0] == "label") return Label(args[1], args[2]);
  if ((args.size() == 6 || args.size() == 7) && args[0] == "import-onnx") {
    return ImportOnnx(args[1], args[2], args[3], args[4], args[5], args.size() == 7 ? args[6] : "");
  }
  if (args.size() == 5 && args[0] == "run-onnx") return RunOnnx(args[1], args[2], args[3], args[4]);
  std::cerr << "usage: xrl_export_check fit ENV STUDENT DATASET_CSV|- OUT_DIR\n"
               "       xrl_export_check import-onnx MODEL_ONNX ENV OUTPUT_KIND OBS_NORM_JSON|- "
               "OUT_JSON [OUTPUT]\n"
               "       xrl_export_check run-onnx MODEL_ONNX OBS_DIM OUTPUT|- OBS_FILE\n"
               "       xrl_export_check label MODEL_JSON OBS_FILE   (continuous-action "
               "policies: their clipped actions)\n";
  return 2;
}
