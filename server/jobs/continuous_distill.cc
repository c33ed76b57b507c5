#include "server/jobs/continuous_distill.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/eval/continuous_fidelity.h"
#include "core/imitation/continuous_dagger.h"
#include "server/jobs/common.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

absl::Status FieldError(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

// Fills d->tree from the spec's TreeOptions; refuses the classification-only settings.
absl::Status ValidateTree(const v1::DistillSpec& in, v1::DistillSpec* d) {
  if (in.has_logreg()) return FieldError("distill.logreg", "only for a STUDENT_LOGREG student");
  if (in.has_linear()) return FieldError("distill.linear", "only for a STUDENT_LINEAR student");
  const v1::TreeOptions& tree = in.tree();
  if (tree.has_criterion() && tree.criterion() != "squared_error") {
    return FieldError("distill.tree.criterion",
                      absl::StrCat("'", tree.criterion(),
                                   "' is for classification trees; a continuous-action dataset "
                                   "takes \"squared_error\" (the default)"));
  }
  if (tree.merge_same_action_leaves()) {
    return FieldError("distill.tree.merge_same_action_leaves",
                      "only for discrete-action datasets (a regression tree's leaves differ)");
  }
  const students::CartOptions options = CartOptionsFrom(tree, students::RegressionCartDefaults());
  if (absl::Status s = options.ValidateFor<rl::Box>(); !s.ok()) {
    return FieldPath("distill.tree", s);
  }
  *d->mutable_tree() = ToProto(options);
  return absl::OkStatus();
}

absl::Status ValidateLinear(const v1::DistillSpec& in, v1::DistillSpec* d) {
  if (in.has_tree()) return FieldError("distill.tree", "only for a STUDENT_TREE student");
  if (in.has_logreg()) return FieldError("distill.logreg", "only for a STUDENT_LOGREG student");
  const students::LinearRegressionOptions options = LinearOptionsFrom(in.linear());
  if (absl::Status s = options.Validate(); !s.ok()) return FieldPath("distill.linear", s);
  *d->mutable_linear() = ToProto(options);
  return absl::OkStatus();
}

// Population standard deviation of each feature of `d` (explain::FeatureStd's definition).
std::vector<double> FeatureStd(const data::ContinuousDataset& d) {
  std::vector<double> mean(d.obs_dim, 0.0), sq(d.obs_dim, 0.0);
  const int n = d.size();
  if (n == 0) return mean;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d.obs_dim; ++j) mean[j] += d.row(i)[j];
  }
  for (double& m : mean) m /= n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d.obs_dim; ++j) {
      const double c = d.row(i)[j] - mean[j];
      sq[j] += c * c;
    }
  }
  for (double& v : sq) v = std::sqrt(v / n);
  return sq;
}

// One continuous distillation: behaviour cloning or DAgger rounds, and the result's figures.
class ContinuousDistillation {
 public:
  ContinuousDistillation(const ArtifactStore& artifacts, const JobRecord& job, JobContext& ctx)
      : artifacts_(artifacts), job_(job), spec_(job.spec.distill()), ctx_(ctx) {}

  absl::StatusOr<JobOutput> Run() {
    absl::StatusOr<data::ContinuousDataset> d = LoadContinuousDataset(artifacts_, spec_.dataset());
    if (!d.ok()) return d.status();
    dataset_ = *std::move(d);
    if (spec_.method() == v1::METHOD_DAGGER || spec_.method() == v1::METHOD_VIPER) {
      absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> t =
          LoadContinuousPolicy(artifacts_, spec_.teacher());
      if (!t.ok()) return t.status();
      teacher_ = *std::move(t);
      dagger_ = DaggerOptionsFrom(spec_.dagger(), {});
      dagger_.viper = spec_.method() == v1::METHOD_VIPER;
    }
    v1::DistillResult* r = result_.mutable_distill();
    r->set_model(job_.id);
    r->set_student(spec_.student());
    r->set_method(spec_.method());
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<rl::ContinuousPolicy> student;
    if (spec_.student() == v1::STUDENT_TREE) {
      const students::CartOptions options =
          CartOptionsFrom(spec_.tree(), students::RegressionCartDefaults());
      absl::StatusOr<students::RegressionTree> tree = Fit<students::RegressionTree>(
          [&](const data::ContinuousDataset& data, std::span<const double> w) {
            return students::FitCart(data, options, w, &ctx_.cancel);
          });
      if (!tree.ok()) return tree.status();
      r->set_fit_seconds(SecondsSince(start));
      artifact_ = tree->ToJson().dump();
      for (double v : tree->FeatureImportances()) r->add_feature_importances(v);
      *r->mutable_tree() = ToProto(*tree);
      student = std::make_unique<students::RegressionTree>(*std::move(tree));
    } else {
      const students::LinearRegressionOptions options = LinearOptionsFrom(spec_.linear());
      absl::StatusOr<students::LinearStudent> model = Fit<students::LinearStudent>(
          [&](const data::ContinuousDataset& data, std::span<const double> w) {
            return students::FitLinearRegression(data, options, w);
          });
      if (!model.ok()) return model.status();
      r->set_fit_seconds(SecondsSince(start));
      artifact_ = model->ToJson().dump();
      *r->mutable_linear() = ToProto(*model, options.alpha);
      student = std::make_unique<students::LinearStudent>(*std::move(model));
    }
    // Against the dataset's own rows (for DAgger too, which trained on more).
    absl::StatusOr<eval::ActionFidelity> fit = eval::DatasetActionFidelity(*student, dataset_);
    if (!fit.ok()) return fit.status();
    r->set_train_mae(fit->mean_abs_difference);
    r->set_train_r_squared(fit->r_squared);
    for (double v : FeatureStd(dataset_)) r->add_feature_std(v);
    return JobOutput(std::move(result_), std::move(artifact_));
  }

 private:
  template <typename Model>
  absl::StatusOr<Model> Fit(const imitation::ContinuousStudentFitter<Model>& fit) {
    if (spec_.method() == v1::METHOD_BC) return fit(dataset_, {});
    v1::JobMetrics metrics;
    v1::DistillMetrics* progress = metrics.mutable_distill();
    progress->set_iterations(dagger_.iterations);
    const rl::TrainCheckpointing checkpointing = CheckpointingOf(job_, ctx_, "rollout steps");
    absl::StatusOr<imitation::ContinuousDaggerResult<Model>> r =
        imitation::RunContinuousDagger<Model>(
            *teacher_, fit, dagger_, &ctx_.cancel,
            [&](const imitation::ContinuousDaggerRound& round) {
              *progress->add_rounds() = ToProto(round);
              ctx_.report(static_cast<double>(round.iteration + 1) / dagger_.iterations, metrics);
            },
            &checkpointing);
    if (!r.ok()) return r.status();
    v1::DistillResult* out = result_.mutable_distill();
    for (const imitation::ContinuousDaggerRound& round : r->rounds) {
      *out->add_rounds() = ToProto(round);
    }
    out->set_best_iteration(r->best_iteration);
    out->set_aggregated_rows(r->dataset.size());
    return *std::move(r->best);
  }

  const ArtifactStore& artifacts_;
  const JobRecord& job_;
  const v1::DistillSpec& spec_;
  JobContext& ctx_;
  data::ContinuousDataset dataset_;
  std::unique_ptr<rl::ContinuousPolicy> teacher_;  // dagger / viper only
  imitation::DaggerOptions dagger_;
  v1::JobResult result_;
  std::string artifact_;  // the fitted student's JSON
};

}  // namespace

absl::StatusOr<ValidatedSpec> ValidateContinuousDistill(const v1::DistillSpec& in,
                                                        const JobRecord& dataset,
                                                        const JobLookup& lookup) {
  ValidatedSpec out;
  v1::DistillSpec* d = out.spec.mutable_distill();
  d->set_dataset(in.dataset());
  d->set_student(in.student());
  d->set_method(in.method() == v1::METHOD_UNSPECIFIED ? v1::METHOD_BC : in.method());
  out.refs = {in.dataset()};
  if (in.student() == v1::STUDENT_TREE) {
    if (absl::Status s = ValidateTree(in, d); !s.ok()) return s;
  } else if (in.student() == v1::STUDENT_LINEAR) {
    if (absl::Status s = ValidateLinear(in, d); !s.ok()) return s;
  } else {
    return FieldError("distill.student",
                      "a continuous-action dataset takes STUDENT_TREE (a regression tree) or "
                      "STUDENT_LINEAR");
  }
  if (in.has_tune()) return FieldError("distill.tune", "only for METHOD_TUNE");
  if (d->method() == v1::METHOD_BC) {
    if (in.has_dagger()) return FieldError("distill.dagger", "only for METHOD_DAGGER");
  } else if (d->method() == v1::METHOD_DAGGER || d->method() == v1::METHOD_VIPER) {
    if (absl::Status s = ValidateDagger(in, dataset, lookup, out); !s.ok()) return s;
  } else {
    return FieldError("distill.method",
                      absl::StrCat(MethodName(d->method()),
                                   " is not offered for continuous actions: METHOD_BC, "
                                   "METHOD_DAGGER or METHOD_VIPER"));
  }
  if (dataset.kind == "collect") {
    d->set_env_id(dataset.spec.collect().env_id());
    d->set_teacher(dataset.spec.collect().teacher());
  } else {
    d->set_env_id(dataset.spec.upload().env_id());
  }
  return out;
}

absl::StatusOr<JobOutput> RunContinuousDistill(const ArtifactStore& artifacts, const JobRecord& job,
                                               JobContext& ctx) {
  return ContinuousDistillation(artifacts, job, ctx).Run();
}

}  // namespace xrl::server::jobs
