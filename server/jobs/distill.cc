// Distill jobs: an interpretable student (CART tree or logistic regression) fitted to a dataset by
// behaviour cloning, or through DAgger / VIPER rounds that ask the dataset's teacher. Datasets of
// continuous-action environments go to continuous_distill.cc.
#include <chrono>

#include "core/eval/fidelity.h"
#include "core/explain/counterfactual.h"
#include "core/imitation/dagger.h"
#include "server/jobs/common.h"
#include "server/jobs/continuous_distill.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

absl::Status FieldError(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

}  // namespace

// Defaults from the collect job, so that round 0 is its dataset exactly.
absl::Status ValidateDagger(const v1::DistillSpec& in, const JobRecord& dataset,
                            const JobLookup& lookup, ValidatedSpec& out) {
  const std::string method = MethodName(in.method());
  if (dataset.kind != "collect") {
    return FieldError("distill.method", absl::StrCat(method,
                                                     " needs a dataset collected from a teacher "
                                                     "(a collect job), not an upload"));
  }
  const v1::CollectSpec& collect = dataset.spec.collect();
  absl::StatusOr<JobRecord> teacher =
      Reference(lookup, "distill.dataset (its teacher)", collect.teacher(), kTeacherKinds);
  if (!teacher.ok()) return teacher.status();
  imitation::DaggerOptions base;
  base.steps_per_iteration = collect.steps();
  base.rollout_seed = collect.seed();
  // An imported teacher has no recorded discount: the Q estimator's default stays.
  if (teacher->kind == "train") base.q.gamma = teacher->spec.train().config().gamma();
  base.viper = in.method() == v1::METHOD_VIPER;
  const imitation::DaggerOptions options = DaggerOptionsFrom(in.dagger(), base);
  if (absl::Status s = options.Validate(); !s.ok()) return FieldPath("distill.dagger", s);
  if (options.viper && teacher->kind == "import" &&
      options.q.estimator == imitation::QEstimator::kCritic) {
    return FieldError("distill.dagger.q_estimator",
                      absl::StrCat("VIPER's critic estimator needs a teacher with a value "
                                   "function; the imported teacher ",
                                   collect.teacher(), " has none: use Q_ESTIMATOR_ROLLOUT"));
  }
  *out.spec.mutable_distill()->mutable_dagger() = ToProto(options);
  out.refs.push_back(collect.teacher());
  return absl::OkStatus();
}

namespace {

// The environment of a SUCCEEDED collect or upload job.
const std::string& DatasetEnv(const JobRecord& dataset) {
  return dataset.kind == "collect" ? dataset.spec.collect().env_id()
                                   : dataset.spec.upload().env_id();
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup& lookup) {
  const v1::DistillSpec& in = spec.distill();
  absl::StatusOr<JobRecord> dataset =
      Reference(lookup, "distill.dataset", in.dataset(), {"collect", "upload"});
  if (!dataset.ok()) return dataset.status();
  // Proto3 enums are open: a client can send any number.
  if (!v1::Student_IsValid(in.student())) {
    return FieldError("distill.student", absl::StrCat("unknown value ", in.student()));
  }
  if (!v1::Method_IsValid(in.method())) {
    return FieldError("distill.method", absl::StrCat("unknown value ", in.method()));
  }
  if (!v1::QEstimator_IsValid(in.dagger().q_estimator())) {
    return FieldError("distill.dagger.q_estimator",
                      absl::StrCat("unknown value ", in.dagger().q_estimator()));
  }
  if (IsContinuousEnv(DatasetEnv(*dataset))) {
    return ValidateContinuousDistill(in, *dataset, lookup);
  }
  if (in.has_linear()) return FieldError("distill.linear", "only for a STUDENT_LINEAR student");
  ValidatedSpec out;
  v1::DistillSpec* d = out.spec.mutable_distill();
  d->set_dataset(in.dataset());
  d->set_student(in.student());
  d->set_method(in.method() == v1::METHOD_UNSPECIFIED ? v1::METHOD_BC : in.method());
  out.refs = {in.dataset()};
  if (in.student() == v1::STUDENT_TREE) {
    if (in.has_logreg()) return FieldError("distill.logreg", "only for a STUDENT_LOGREG student");
    const students::CartOptions tree = CartOptionsFrom(in.tree());
    if (absl::Status s = tree.ValidateFor<rl::Discrete>(); !s.ok()) {
      return FieldPath("distill.tree", s);
    }
    *d->mutable_tree() = ToProto(tree);
  } else if (in.student() == v1::STUDENT_LOGREG) {
    if (in.has_tree()) return FieldError("distill.tree", "only for a STUDENT_TREE student");
    const students::LogRegOptions logreg = LogRegOptionsFrom(in.logreg());
    if (absl::Status s = logreg.Validate(); !s.ok())
      return FieldPath("distill.logreg", s,
                       [](const std::string& f) { return f == "C" ? std::string("c") : f; });
    *d->mutable_logreg() = ToProto(logreg);
  } else if (in.student() == v1::STUDENT_LINEAR) {
    return FieldError("distill.student",
                      "STUDENT_LINEAR is for continuous-action datasets; this one is " +
                          DatasetEnv(*dataset) + "'s (STUDENT_TREE or STUDENT_LOGREG)");
  } else {
    return FieldError("distill.student", "required: STUDENT_TREE or STUDENT_LOGREG");
  }
  if (in.has_tune() && d->method() != v1::METHOD_TUNE) {
    return FieldError("distill.tune", "only for METHOD_TUNE");
  }
  if (d->method() == v1::METHOD_TUNE) {
    if (in.student() != v1::STUDENT_TREE) {
      return FieldError("distill.method", "METHOD_TUNE tunes trees only (student STUDENT_TREE)");
    }
    if (in.has_dagger())
      return FieldError("distill.dagger", "only for METHOD_DAGGER or METHOD_VIPER");
    const tune::TuneOptions tune = TuneOptionsFrom(in.tune());
    if (absl::Status s = tune.Validate(); !s.ok()) return FieldPath("distill.tune", s);
    *d->mutable_tune() = ToProto(tune);
  } else if (d->method() == v1::METHOD_BC) {
    if (in.has_dagger())
      return FieldError("distill.dagger", "only for METHOD_DAGGER or METHOD_VIPER");
  } else if (absl::Status s = ValidateDagger(in, *dataset, lookup, out); !s.ok()) {
    return s;
  }
  if (dataset->kind == "collect") {
    d->set_env_id(dataset->spec.collect().env_id());
    d->set_teacher(dataset->spec.collect().teacher());
  } else {
    d->set_env_id(dataset->spec.upload().env_id());
  }
  return out;
}

// One distillation: fits with behaviour cloning or through DAgger/VIPER rounds, and fills the
// result's method-specific figures.
class Distillation {
 public:
  Distillation(const ArtifactStore& artifacts, const JobRecord& job, JobContext& ctx)
      : artifacts_(artifacts), job_(job), spec_(job.spec.distill()), ctx_(ctx) {}

  absl::StatusOr<JobOutput> Run() {
    absl::StatusOr<data::Dataset> d = LoadDataset(artifacts_, spec_.dataset());
    if (!d.ok()) return d.status();
    dataset_ = *std::move(d);
    if (spec_.method() == v1::METHOD_DAGGER || spec_.method() == v1::METHOD_VIPER) {
      absl::StatusOr<std::unique_ptr<rl::Policy>> t = LoadPolicy(artifacts_, spec_.teacher());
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
    std::unique_ptr<rl::Policy> student;
    if (spec_.student() == v1::STUDENT_TREE) {
      const students::CartOptions options = CartOptionsFrom(spec_.tree());
      absl::StatusOr<students::DecisionTree> tree =
          Fit<students::DecisionTree>([&](const data::Dataset& data, std::span<const double> w) {
            return students::FitCart(data, options, w, &ctx_.cancel);
          });
      if (!tree.ok()) return tree.status();
      if (spec_.method() == v1::METHOD_TUNE) {
        tree = Tune(*tree);
        if (!tree.ok()) return tree.status();
      }
      r->set_fit_seconds(SecondsSince(start));
      artifact_ = tree->ToJson().dump();
      for (double v : tree->FeatureImportances()) r->add_feature_importances(v);
      *r->mutable_tree() = ToProto(*tree);
      student = std::make_unique<students::DecisionTree>(*std::move(tree));
    } else {
      const students::LogRegOptions options = LogRegOptionsFrom(spec_.logreg());
      absl::StatusOr<students::LogisticRegression> model = Fit<students::LogisticRegression>(
          [&](const data::Dataset& data, std::span<const double> w) {
            return students::FitLogisticRegression(data, options, w, &ctx_.cancel);
          });
      if (!model.ok()) return model.status();
      r->set_fit_seconds(SecondsSince(start));
      artifact_ = model->ToJson().dump();
      for (double v : model->FeatureImportances()) r->add_feature_importances(v);
      *r->mutable_logreg() = ToProto(*model);
      student = std::make_unique<students::LogisticRegression>(*std::move(model));
    }
    // Agreement with the teacher's labels on the collected dataset (for DAgger and VIPER too,
    // though they trained on more).
    absl::StatusOr<double> accuracy = eval::DatasetAgreement(*student, dataset_);
    if (!accuracy.ok()) return accuracy.status();
    r->set_train_accuracy(*accuracy);
    for (double v : explain::FeatureStd(dataset_)) r->add_feature_std(v);
    return JobOutput(std::move(result_), std::move(artifact_));
  }

 private:
  // METHOD_TUNE: the behaviour-cloning `start`, and for depth-2 MountainCar-v0 the exhaustive
  // grid's best tree, each tuned for return on the search set; the better wins (best_start.h).
  absl::StatusOr<students::DecisionTree> Tune(const students::DecisionTree& start) {
    v1::JobMetrics metrics;
    v1::TuneProgress* progress = metrics.mutable_distill()->mutable_tune();
    const tune::TuneOptions options = TuneOptionsFrom(spec_.tune());
    const int max_depth = CartOptionsFrom(spec_.tree()).max_depth;
    const int starts = tune::MaxStarts(start.env_id(), max_depth, options);
    absl::StatusOr<tune::BestStartResult> tuned = tune::TuneFromBestStart(
        start, max_depth, options, &ctx_.cancel, [&](int index, const tune::TuneProgress& p) {
          progress->set_evaluations(p.evaluations);
          progress->set_best_search_return(p.best_search_return);
          ctx_.report((index + static_cast<double>(p.evaluations) / options.budget) / starts,
                      metrics);
        });
    if (!tuned.ok()) return tuned.status();
    *result_.mutable_distill()->mutable_tune() = ToProto(*tuned);
    return *std::move(tuned->tuned.tree);
  }

  template <typename Model>
  absl::StatusOr<Model> Fit(const imitation::StudentFitter<Model>& fit) {
    if (spec_.method() == v1::METHOD_BC || spec_.method() == v1::METHOD_TUNE) {
      return fit(dataset_, {});
    }
    v1::JobMetrics metrics;
    v1::DistillMetrics* progress = metrics.mutable_distill();
    progress->set_iterations(dagger_.iterations);
    const rl::TrainCheckpointing checkpointing = CheckpointingOf(job_, ctx_, "rollout steps");
    absl::StatusOr<imitation::DaggerResult<Model>> r = imitation::RunDagger<Model>(
        *teacher_, fit, dagger_, &ctx_.cancel,
        [&](const imitation::DaggerRound& round) {
          *progress->add_rounds() = ToProto(round);
          ctx_.report(static_cast<double>(round.iteration + 1) / dagger_.iterations, metrics);
        },
        &checkpointing);
    if (!r.ok()) return r.status();
    v1::DistillResult* out = result_.mutable_distill();
    for (const imitation::DaggerRound& round : r->rounds) *out->add_rounds() = ToProto(round);
    out->set_best_iteration(r->best_iteration);
    out->set_aggregated_rows(r->dataset.size());
    return *std::move(r->best);
  }

  const ArtifactStore& artifacts_;
  const JobRecord& job_;
  const v1::DistillSpec& spec_;
  JobContext& ctx_;
  data::Dataset dataset_;
  std::unique_ptr<rl::Policy> teacher_;  // dagger / viper only
  imitation::DaggerOptions dagger_;
  v1::JobResult result_;
  std::string artifact_;  // the fitted student's JSON
};

}  // namespace

JobKind DistillKind(const ArtifactStore* artifacts) {
  return {.name = "distill",
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            if (IsContinuousEnv(job.spec.distill().env_id())) {
              return RunContinuousDistill(*artifacts, job, ctx);
            }
            return Distillation(*artifacts, job, ctx).Run();
          }};
}

}  // namespace xrl::server::jobs
