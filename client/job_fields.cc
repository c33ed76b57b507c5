#include "client/job_fields.h"

#include <google/protobuf/descriptor.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/enum_names.h"

namespace xrl::client {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// One value of `field`; `index` < 0 for a singular field.
std::string FieldText(const Message& message, const FieldDescriptor* field, int index) {
  const Reflection* r = message.GetReflection();
  const bool rep = index >= 0;
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      return absl::StrCat(rep ? r->GetRepeatedInt32(message, field, index)
                              : r->GetInt32(message, field));
    case FieldDescriptor::CPPTYPE_INT64:
      return absl::StrCat(rep ? r->GetRepeatedInt64(message, field, index)
                              : r->GetInt64(message, field));
    case FieldDescriptor::CPPTYPE_UINT32:
      return absl::StrCat(rep ? r->GetRepeatedUInt32(message, field, index)
                              : r->GetUInt32(message, field));
    case FieldDescriptor::CPPTYPE_UINT64:
      return absl::StrCat(rep ? r->GetRepeatedUInt64(message, field, index)
                              : r->GetUInt64(message, field));
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return Number(rep ? r->GetRepeatedDouble(message, field, index)
                        : r->GetDouble(message, field));
    case FieldDescriptor::CPPTYPE_FLOAT:
      return Number(rep ? r->GetRepeatedFloat(message, field, index) : r->GetFloat(message, field));
    case FieldDescriptor::CPPTYPE_BOOL:
      return (rep ? r->GetRepeatedBool(message, field, index) : r->GetBool(message, field))
                 ? "true"
                 : "false";
    case FieldDescriptor::CPPTYPE_ENUM:
      return (rep ? r->GetRepeatedEnum(message, field, index) : r->GetEnum(message, field))->name();
    case FieldDescriptor::CPPTYPE_STRING:
      return rep ? r->GetRepeatedString(message, field, index) : r->GetString(message, field);
    case FieldDescriptor::CPPTYPE_MESSAGE:
      return absl::StrCat("{",
                          OptionsLine(rep ? r->GetRepeatedMessage(message, field, index)
                                          : r->GetMessage(message, field)),
                          "}");
  }
  return "?";
}

std::string Join(const auto& values) { return absl::StrJoin(values, ", "); }

// "Pole Angle 0.61, Pole Angular Velocity 0.39": the features that matter, largest first,
// named by `names` where it knows them.
std::string Importances(const google::protobuf::RepeatedField<double>& importances,
                        const std::map<int, std::string>& names) {
  std::vector<std::pair<double, int>> nonzero;
  for (int i = 0; i < importances.size(); ++i) {
    if (importances[i] != 0.0) nonzero.emplace_back(importances[i], i);
  }
  if (nonzero.empty()) return importances.empty() ? "-" : "all 0";
  std::stable_sort(nonzero.begin(), nonzero.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> parts;
  for (const auto& [value, i] : nonzero) {
    auto it = names.find(i);
    const std::string name = it != names.end() ? it->second : absl::StrCat("feature ", i);
    parts.push_back(absl::StrFormat("%s %.3f", name, value));
  }
  return Join(parts);
}

void AddDistillResult(const v1::DistillResult& r, FieldRows& rows) {
  rows.emplace_back("student", StudentName(r.student()));
  rows.emplace_back("method", MethodName(r.method()));
  if (r.has_train_mae()) {  // a continuous-action student: distances, not agreement
    rows.emplace_back("train_mae", Number(r.train_mae()));
    rows.emplace_back("train_r_squared", Number(r.train_r_squared()));
  } else {
    rows.emplace_back("train_accuracy", Number(r.train_accuracy()));
  }
  rows.emplace_back("fit_seconds", Number(r.fit_seconds()));
  std::map<int, std::string> names;
  if (r.has_tree()) {
    rows.emplace_back("n_leaves", absl::StrCat(r.tree().n_leaves()));
    rows.emplace_back("depth", absl::StrCat(r.tree().depth()));
    rows.emplace_back("criterion", r.tree().criterion());
    // A feature with a non-zero importance is split on, so its name is at a node.
    for (const v1::TreeNode& node : r.tree().nodes()) {
      if (node.feature() >= 0) names[node.feature()] = node.feature_name();
    }
  } else if (r.has_logreg()) {
    rows.emplace_back("standardized", r.logreg().standardized() ? "true" : "false");
    rows.emplace_back("iterations", absl::StrCat(r.logreg().iterations()));
    for (int i = 0; i < r.logreg().feature_names_size(); ++i) {
      names[i] = r.logreg().feature_names(i);
    }
  } else if (r.has_linear()) {
    rows.emplace_back("alpha", Number(r.linear().alpha()));
    for (const v1::LinearRow& row : r.linear().rows()) {
      std::vector<std::string> terms = {Number(row.intercept())};
      for (int j = 0; j < row.weights_size() && j < r.linear().feature_names_size(); ++j) {
        terms.push_back(absl::StrCat(Number(row.weights(j)), " * ", r.linear().feature_names(j)));
      }
      rows.emplace_back(row.action_name(), absl::StrJoin(terms, " + "));
    }
  }
  rows.emplace_back("feature_importances", Importances(r.feature_importances(), names));
  if (r.rounds_size() > 0) {
    rows.emplace_back("rounds", absl::StrCat(r.rounds_size()));
    rows.emplace_back("best_iteration", absl::StrCat(r.best_iteration()));
    for (const v1::DaggerRound& round : r.rounds()) {
      if (round.iteration() != r.best_iteration()) continue;
      rows.emplace_back("best_eval_return", absl::StrCat(Number(round.eval_mean_return()), " ± ",
                                                         Number(round.eval_std_return())));
    }
    rows.emplace_back("aggregated_rows", absl::StrCat(r.aggregated_rows()));
  }
}

void AddEvaluateResult(const v1::EvaluateResult& r, FieldRows& rows) {
  rows.emplace_back("episodes", absl::StrCat(r.episodes()));
  rows.emplace_back("mean_return", Number(r.mean_return()));
  rows.emplace_back("std_return", Number(r.std_return()));
  rows.emplace_back("min_return", Number(r.min_return()));
  rows.emplace_back("max_return", Number(r.max_return()));
  rows.emplace_back("solved", absl::StrCat(r.solved() ? "yes" : "no", " (threshold ",
                                           Number(r.reward_threshold()), ")"));
  if (r.has_fidelity()) rows.emplace_back("fidelity", Number(r.fidelity()));
  if (r.has_action_mae()) {
    rows.emplace_back("action_mae", Number(r.action_mae()));
    rows.emplace_back("action_r_squared", Number(r.action_r_squared()));
  }
}

void AddDatasetResult(const v1::DatasetResult& r, FieldRows& rows) {
  rows.emplace_back("rows", absl::StrCat(r.rows()));
  rows.emplace_back("episodes", absl::StrCat(r.episodes()));
  rows.emplace_back("class_counts", Join(r.class_counts()));
}

}  // namespace

std::string Number(double value) { return absl::StrFormat("%.6g", value); }

std::string OptionsLine(const Message& message) {
  std::vector<const FieldDescriptor*> fields;
  message.GetReflection()->ListFields(message, &fields);
  std::vector<std::string> parts;
  for (const FieldDescriptor* field : fields) {
    if (!field->is_repeated()) {
      parts.push_back(absl::StrCat(field->name(), "=", FieldText(message, field, -1)));
      continue;
    }
    std::vector<std::string> values;
    const int n = message.GetReflection()->FieldSize(message, field);
    for (int i = 0; i < n; ++i) values.push_back(FieldText(message, field, i));
    parts.push_back(absl::StrCat(field->name(), "=", absl::StrJoin(values, ",")));
  }
  return absl::StrJoin(parts, " ");
}

std::string SpecEnv(const v1::JobSpec& spec) {
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain:
      return spec.train().env_id();
    case v1::JobSpec::kCollect:
      return spec.collect().env_id();
    case v1::JobSpec::kDistill:
      return spec.distill().env_id();
    case v1::JobSpec::kEvaluate:
      return spec.evaluate().env_id();
    case v1::JobSpec::kPipeline:
      return absl::StrJoin(spec.pipeline().env_ids(), ",");
    case v1::JobSpec::kUpload:
      return spec.upload().env_id();
    case v1::JobSpec::kTeacherImport:
      return spec.teacher_import().env_id();
    case v1::JobSpec::KIND_NOT_SET:
      break;
  }
  return "";
}

FieldRows SpecRows(const v1::JobSpec& spec) {
  FieldRows rows;
  auto add_if = [&rows](bool present, const std::string& name, const std::string& value) {
    if (present) rows.emplace_back(name, value);
  };
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain: {
      const v1::TrainSpec& s = spec.train();
      rows.emplace_back("env_id", s.env_id());
      rows.emplace_back("seed", absl::StrCat(s.seed()));
      rows.emplace_back("timesteps",
                        s.has_timesteps() ? absl::StrCat(s.timesteps()) : "the preset's");
      add_if(s.has_config(), "config", OptionsLine(s.config()));
      break;
    }
    case v1::JobSpec::kCollect: {
      const v1::CollectSpec& s = spec.collect();
      rows.emplace_back("teacher", s.teacher());
      add_if(!s.env_id().empty(), "env_id", s.env_id());
      add_if(s.has_steps(), "steps", absl::StrCat(s.steps()));
      add_if(s.has_seed(), "seed", absl::StrCat(s.seed()));
      break;
    }
    case v1::JobSpec::kDistill: {
      const v1::DistillSpec& s = spec.distill();
      rows.emplace_back("dataset", s.dataset());
      add_if(!s.env_id().empty(), "env_id", s.env_id());
      add_if(!s.teacher().empty(), "teacher", s.teacher());
      rows.emplace_back("student", StudentName(s.student()));
      rows.emplace_back("method", MethodName(s.method() == v1::METHOD_UNSPECIFIED
                                                 ? v1::METHOD_BC  // the server's reading
                                                 : s.method()));
      add_if(s.has_tree(), "tree", OptionsLine(s.tree()));
      add_if(s.has_logreg(), "logreg", OptionsLine(s.logreg()));
      add_if(s.has_dagger(), "dagger", OptionsLine(s.dagger()));
      break;
    }
    case v1::JobSpec::kEvaluate: {
      const v1::EvaluateSpec& s = spec.evaluate();
      rows.emplace_back("policy", s.policy());
      add_if(!s.env_id().empty(), "env_id", s.env_id());
      add_if(!s.teacher().empty(), "teacher", s.teacher());
      add_if(s.has_episodes(), "episodes", absl::StrCat(s.episodes()));
      add_if(s.has_seed(), "seed", absl::StrCat(s.seed()));
      break;
    }
    case v1::JobSpec::kPipeline: {
      const v1::PipelineSpec& s = spec.pipeline();
      rows.emplace_back("env_ids", Join(s.env_ids()));
      rows.emplace_back("seed", absl::StrCat(s.seed()));
      rows.emplace_back("timesteps",
                        s.has_timesteps() ? absl::StrCat(s.timesteps()) : "each preset's");
      add_if(s.has_steps(), "steps", absl::StrCat(s.steps()));
      add_if(s.has_episodes(), "episodes", absl::StrCat(s.episodes()));
      add_if(s.depths_size() > 0, "depths", Join(s.depths()));
      std::vector<std::string> methods;
      for (int m : s.methods()) methods.push_back(MethodName(static_cast<v1::Method>(m)));
      add_if(!methods.empty(), "methods", Join(methods));
      add_if(s.has_logreg(), "logreg", s.logreg() ? "true" : "false");
      break;
    }
    case v1::JobSpec::kUpload:
      rows.emplace_back("env_id", spec.upload().env_id());
      rows.emplace_back("bytes", absl::StrCat(spec.upload().bytes()));
      break;
    case v1::JobSpec::kTeacherImport: {
      const v1::TeacherImportSpec& s = spec.teacher_import();
      rows.emplace_back("env_id", s.env_id());
      rows.emplace_back("bytes", absl::StrCat(s.bytes()));
      rows.emplace_back("output", s.output());
      rows.emplace_back("output_kind", s.output_kind());
      rows.emplace_back("obs_norm", s.obs_norm() ? "true" : "false");
      break;
    }
    case v1::JobSpec::KIND_NOT_SET:
      break;
  }
  return rows;
}

FieldRows MetricsRows(const v1::JobMetrics& metrics) {
  FieldRows rows;
  switch (metrics.kind_case()) {
    case v1::JobMetrics::kTrain: {
      const v1::TrainMetrics& m = metrics.train();
      rows.emplace_back("timesteps", absl::StrCat(m.timesteps(), "/", m.total_timesteps()));
      rows.emplace_back("episodes", absl::StrCat(m.episodes()));
      rows.emplace_back("mean_return", Number(m.mean_return()));
      rows.emplace_back("steps_per_second", absl::StrFormat("%.0f", m.steps_per_second()));
      break;
    }
    case v1::JobMetrics::kDistill: {
      const v1::DistillMetrics& m = metrics.distill();
      rows.emplace_back("round", absl::StrCat(m.rounds_size(), "/", m.iterations()));
      if (m.rounds_size() > 0) {
        const v1::DaggerRound& last = m.rounds(m.rounds_size() - 1);
        rows.emplace_back("rows", absl::StrCat(last.rows()));
        rows.emplace_back("eval_return", Number(last.eval_mean_return()));
      }
      break;
    }
    case v1::JobMetrics::kPipeline: {
      const v1::PipelineMetrics& m = metrics.pipeline();
      int finished = 0;
      for (const v1::PipelineChild& c : m.children()) {
        finished +=
            c.state() == v1::SUCCEEDED || c.state() == v1::FAILED || c.state() == v1::CANCELLED;
      }
      rows.emplace_back("children", absl::StrCat(finished, "/", m.children_size(), " done"));
      rows.emplace_back("agents", absl::StrCat(m.agents_size()));
      break;
    }
    case v1::JobMetrics::KIND_NOT_SET:
      break;
  }
  return rows;
}

FieldRows ResultRows(const v1::JobResult& result) {
  FieldRows rows;
  switch (result.kind_case()) {
    case v1::JobResult::kTrain: {
      const v1::TrainResult& r = result.train();
      rows.emplace_back("env_id", r.env_id());
      rows.emplace_back("timesteps", absl::StrCat(r.timesteps()));
      rows.emplace_back("selected_timesteps", absl::StrCat(r.selected_timesteps()));
      rows.emplace_back("mean_return", Number(r.mean_return()));
      rows.emplace_back("wall_seconds", Number(r.wall_seconds()));
      break;
    }
    case v1::JobResult::kCollect:
      AddDatasetResult(result.collect(), rows);
      break;
    case v1::JobResult::kUpload:
      AddDatasetResult(result.upload(), rows);
      break;
    case v1::JobResult::kTeacherImport:
      rows.emplace_back("teacher", result.teacher_import().teacher());
      rows.emplace_back("env_id", result.teacher_import().env_id());
      if (result.teacher_import().action_dim() > 0) {
        rows.emplace_back("action_dim", absl::StrCat(result.teacher_import().action_dim()));
      } else {
        rows.emplace_back("num_actions", absl::StrCat(result.teacher_import().num_actions()));
      }
      break;
    case v1::JobResult::kDistill:
      AddDistillResult(result.distill(), rows);
      break;
    case v1::JobResult::kEvaluate:
      AddEvaluateResult(result.evaluate(), rows);
      break;
    case v1::JobResult::kPipeline: {
      const v1::PipelineResult& r = result.pipeline();
      rows.emplace_back("report", r.report());
      rows.emplace_back("files", absl::StrCat(r.files_size()));
      rows.emplace_back("wall_seconds", Number(r.wall_seconds()));
      break;
    }
    case v1::JobResult::KIND_NOT_SET:
      break;
  }
  return rows;
}

}  // namespace xrl::client
