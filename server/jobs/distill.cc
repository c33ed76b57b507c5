// Distill jobs: an interpretable student fitted to a dataset by behaviour cloning, through DAgger /
// VIPER rounds that ask the dataset's teacher, or (trees of discrete-action datasets) tuned for
// return. One module for both action kinds: OnActionSpace picks the action space once, from the
// dataset's environment, and the rest is written once over the ActionKind<Space> traits:
//   rl::Discrete: STUDENT_TREE (a classification tree), STUDENT_OBLIQUE or STUDENT_LOGREG;
//   METHOD_BC,
//     METHOD_DAGGER, METHOD_VIPER or METHOD_TUNE; fit quality: agreement with the dataset's
//     actions (train_accuracy).
//   rl::Box: STUDENT_TREE (a regression tree), STUDENT_OBLIQUE or STUDENT_LINEAR; METHOD_BC,
//   METHOD_DAGGER or
//     METHOD_VIPER; fit quality: action MAE and R^2 against the dataset's actions.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/eval/fidelity.h"
#include "core/imitation/dagger.h"
#include "core/rl/action_space.h"
#include "core/students/oblique_rounding.h"
#include "core/students/oblique_tree.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

absl::Status FieldError(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

// What a distill job does differently per action kind; everything else is written once below.
template <rl::ActionSpace Space>
struct ActionKind;

template <>
struct ActionKind<rl::Discrete> {
  using Dataset = data::Dataset;
  // The student beside the tree, and its spec message.
  using Linear = students::LogisticRegression;
  static constexpr v1::Student kLinearStudent = v1::STUDENT_LOGREG;
  static students::CartOptions TreeDefaults() { return {}; }

  // Fills d->logreg from the spec's LogRegOptions.
  static absl::Status NormaliseLinear(const v1::DistillSpec& in, v1::DistillSpec* d) {
    const students::LogRegOptions logreg = LogRegOptionsFrom(in.logreg());
    if (absl::Status s = logreg.Validate(); !s.ok()) {
      return FieldPath("distill.logreg", s,
                       [](const std::string& f) { return f == "C" ? std::string("c") : f; });
    }
    *d->mutable_logreg() = ToProto(logreg);
    return absl::OkStatus();
  }

  static std::function<absl::StatusOr<Linear>(const Dataset&, std::span<const double>)>
  LinearFitter(const v1::DistillSpec& spec, const util::CancelToken* cancel) {
    return [options = LogRegOptionsFrom(spec.logreg()), cancel](const Dataset& data,
                                                                std::span<const double> w) {
      return students::FitLogisticRegression(data, options, w, cancel);
    };
  }

  static void AddLinear(const Linear& model, const v1::DistillSpec&, v1::DistillResult* r) {
    for (double v : model.FeatureImportances()) r->add_feature_importances(v);
    *r->mutable_logreg() = ToProto(model);
  }

  // Agreement with the teacher's labels.
  static absl::Status AddFit(const rl::Policy& student, const Dataset& d, v1::DistillResult* r) {
    absl::StatusOr<eval::Fidelity<rl::Discrete>> fit =
        eval::DatasetFidelity<rl::Discrete>(student, d);
    if (!fit.ok()) return fit.status();
    r->set_train_accuracy(fit->agreement);
    return absl::OkStatus();
  }
};

template <>
struct ActionKind<rl::Box> {
  using Dataset = data::ContinuousDataset;
  using Linear = students::LinearStudent;
  static constexpr v1::Student kLinearStudent = v1::STUDENT_LINEAR;
  static students::CartOptions TreeDefaults() { return students::RegressionCartDefaults(); }

  static absl::Status NormaliseLinear(const v1::DistillSpec& in, v1::DistillSpec* d) {
    const students::LinearRegressionOptions linear = LinearOptionsFrom(in.linear());
    if (absl::Status s = linear.Validate(); !s.ok()) return FieldPath("distill.linear", s);
    *d->mutable_linear() = ToProto(linear);
    return absl::OkStatus();
  }

  // (Least squares has no iterations to cancel.)
  static std::function<absl::StatusOr<Linear>(const Dataset&, std::span<const double>)>
  LinearFitter(const v1::DistillSpec& spec, const util::CancelToken*) {
    return [options = LinearOptionsFrom(spec.linear())](const Dataset& data,
                                                        std::span<const double> w) {
      return students::FitLinearRegression(data, options, w);
    };
  }

  static void AddLinear(const Linear& model, const v1::DistillSpec& spec, v1::DistillResult* r) {
    *r->mutable_linear() = ToProto(model, LinearOptionsFrom(spec.linear()).alpha);
  }

  // Distances to the teacher's actions (there is no "same action" for real-valued controls).
  static absl::Status AddFit(const rl::ContinuousPolicy& student, const Dataset& d,
                             v1::DistillResult* r) {
    absl::StatusOr<eval::Fidelity<rl::Box>> fit = eval::DatasetFidelity<rl::Box>(student, d);
    if (!fit.ok()) return fit.status();
    r->set_train_mae(fit->mean_abs_difference);
    r->set_train_r_squared(fit->r_squared);
    return absl::OkStatus();
  }
};

// The environment of a SUCCEEDED collect or upload job.
const std::string& DatasetEnv(const JobRecord& dataset) {
  return dataset.kind == JobKindId::kCollect ? dataset.spec.collect().env_id()
                                             : dataset.spec.upload().env_id();
}

// Fills out.spec's `dagger` for a METHOD_DAGGER / METHOD_VIPER spec, with defaults from the collect
// job `dataset` (so that round 0 is its dataset exactly) and the teacher's discount, and adds the
// teacher to out.refs. INVALID_ARGUMENT for an upload (it has no teacher to ask).
absl::Status ValidateDagger(const v1::DistillSpec& in, const JobRecord& dataset,
                            const JobLookup& lookup, ValidatedSpec& out) {
  const std::string method = MethodName(in.method());
  if (dataset.kind != JobKindId::kCollect) {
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
  if (teacher->kind == JobKindId::kTrain) base.q.gamma = teacher->spec.train().config().gamma();
  base.viper = in.method() == v1::METHOD_VIPER;
  const imitation::DaggerOptions options = DaggerOptionsFrom(in.dagger(), base);
  if (absl::Status s = options.Validate(); !s.ok()) return FieldPath("distill.dagger", s);
  if (options.viper && teacher->kind == JobKindId::kImport &&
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

// An oblique tree's default options for the kind (its criterion).
template <rl::ActionSpace Space>
students::ObliqueOptions ObliqueDefaults() {
  return Space::kContinuous ? students::RegressionObliqueDefaults() : students::ObliqueOptions{};
}

// The student and its options: STUDENT_TREE, STUDENT_OBLIQUE or the kind's linear student, and no
// options message of another student. Fills d's options message, every field set.
template <rl::ActionSpace Space>
absl::Status ValidateStudent(const v1::DistillSpec& in, const std::string& env_id,
                             v1::DistillSpec* d) {
  using Kind = ActionKind<Space>;
  const std::string choices =
      absl::StrCat("STUDENT_TREE, STUDENT_OBLIQUE or ", v1::Student_Name(Kind::kLinearStudent));
  if (in.student() == v1::STUDENT_UNSPECIFIED) {
    return FieldError("distill.student", "required: " + choices);
  }
  if (in.student() != v1::STUDENT_TREE && in.student() != v1::STUDENT_OBLIQUE &&
      in.student() != Kind::kLinearStudent) {
    return FieldError("distill.student",
                      absl::StrCat(v1::Student_Name(in.student()), " is for ",
                                   Space::kContinuous ? "discrete" : "continuous",
                                   "-action datasets; this one is ", env_id, "'s (", choices, ")"));
  }
  const std::pair<bool, v1::Student> options[] = {{in.has_tree(), v1::STUDENT_TREE},
                                                  {in.has_logreg(), v1::STUDENT_LOGREG},
                                                  {in.has_linear(), v1::STUDENT_LINEAR},
                                                  {in.has_oblique(), v1::STUDENT_OBLIQUE}};
  for (const auto& [present, student] : options) {
    if (present && student != in.student()) {
      return FieldError(absl::StrCat("distill.", StudentName(student)),
                        absl::StrCat("only for a ", v1::Student_Name(student), " student"));
    }
  }
  if (in.student() == v1::STUDENT_OBLIQUE) {
    const students::ObliqueOptions oblique =
        ObliqueOptionsFrom(in.oblique(), ObliqueDefaults<Space>());
    if (absl::Status s = oblique.template ValidateFor<Space>(); !s.ok()) {
      return FieldPath("distill.oblique", s);
    }
    *d->mutable_oblique() = ToProto(oblique);
    return absl::OkStatus();
  }
  if (in.student() != v1::STUDENT_TREE) return Kind::NormaliseLinear(in, d);
  const students::CartOptions tree = CartOptionsFrom(in.tree(), Kind::TreeDefaults());
  if (absl::Status s = tree.template ValidateFor<Space>(); !s.ok()) {
    return FieldPath("distill.tree", s);
  }
  *d->mutable_tree() = ToProto(tree);
  return absl::OkStatus();
}

// The normalised spec of a distillation of `dataset` (a SUCCEEDED collect or upload job).
template <rl::ActionSpace Space>
absl::StatusOr<ValidatedSpec> ValidateFor(const v1::DistillSpec& in, const JobRecord& dataset,
                                          const JobLookup& lookup) {
  ValidatedSpec out;
  v1::DistillSpec* d = out.spec.mutable_distill();
  d->set_dataset(in.dataset());
  d->set_student(in.student());
  d->set_method(in.method() == v1::METHOD_UNSPECIFIED ? v1::METHOD_BC : in.method());
  out.refs = {in.dataset()};
  if (absl::Status s = ValidateStudent<Space>(in, DatasetEnv(dataset), d); !s.ok()) return s;
  if (in.has_tune() && d->method() != v1::METHOD_TUNE) {
    return FieldError("distill.tune", "only for METHOD_TUNE");
  }
  if (d->method() == v1::METHOD_TUNE) {
    // Tuning searches leaf actions, which only classification trees have.
    if (Space::kContinuous) {
      return FieldError("distill.method",
                        "METHOD_TUNE (return tuning) is not offered for continuous actions: "
                        "METHOD_BC, METHOD_DAGGER or METHOD_VIPER");
    }
    if (in.student() != v1::STUDENT_TREE) {
      return FieldError("distill.method", "METHOD_TUNE tunes trees only (student STUDENT_TREE)");
    }
    if (in.has_dagger()) {
      return FieldError("distill.dagger", "only for METHOD_DAGGER or METHOD_VIPER");
    }
    const tune::TuneOptions tune = TuneOptionsFrom(in.tune());
    if (absl::Status s = tune.Validate(); !s.ok()) return FieldPath("distill.tune", s);
    *d->mutable_tune() = ToProto(tune);
  } else if (d->method() == v1::METHOD_BC) {
    if (in.has_dagger()) {
      return FieldError("distill.dagger", "only for METHOD_DAGGER or METHOD_VIPER");
    }
  } else if (absl::Status s = ValidateDagger(in, dataset, lookup, out); !s.ok()) {
    return s;
  }
  d->set_env_id(DatasetEnv(dataset));
  if (dataset.kind == JobKindId::kCollect) d->set_teacher(dataset.spec.collect().teacher());
  return out;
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
  return OnActionSpace(DatasetEnv(*dataset), [&]<typename Space>(Space) {
    return ValidateFor<Space>(in, *dataset, lookup);
  });
}

// One distillation of a spec ValidateFor<Space> stored: fits with behaviour cloning or through
// DAgger/VIPER rounds (or tunes), and fills the result's method-specific figures.
template <rl::ActionSpace Space>
class Distillation {
  using Kind = ActionKind<Space>;
  using Dataset = typename Kind::Dataset;
  template <typename Model>
  using Fitter = std::function<absl::StatusOr<Model>(const Dataset&, std::span<const double>)>;

 public:
  Distillation(const ArtifactStore& artifacts, const JobRecord& job, JobContext& ctx)
      : artifacts_(artifacts), job_(job), spec_(job.spec.distill()), ctx_(ctx) {}

  absl::StatusOr<JobOutput> Run() {
    absl::StatusOr<Dataset> d = LoadDataset<Space>(artifacts_, spec_.dataset());
    if (!d.ok()) return d.status();
    dataset_ = *std::move(d);
    if (spec_.method() == v1::METHOD_DAGGER || spec_.method() == v1::METHOD_VIPER) {
      auto t = LoadPolicy<Space>(artifacts_, spec_.teacher());
      if (!t.ok()) return t.status();
      teacher_ = *std::move(t);
      dagger_ = DaggerOptionsFrom(spec_.dagger(), {});
      dagger_.viper = spec_.method() == v1::METHOD_VIPER;
    }
    v1::DistillResult* r = result_.mutable_distill();
    r->set_model(job_.id);
    r->set_student(spec_.student());
    r->set_method(spec_.method());
    absl::StatusOr<std::unique_ptr<typename Space::Policy>> student =
        spec_.student() == v1::STUDENT_TREE      ? FitTree()
        : spec_.student() == v1::STUDENT_OBLIQUE ? FitOblique()
                                                 : FitLinear();
    if (!student.ok()) return student.status();
    // Against the dataset's own rows (for DAgger and VIPER too, though they trained on more).
    if (absl::Status s = Kind::AddFit(**student, dataset_, r); !s.ok()) return s;
    for (double v : dataset_.FeatureStd()) r->add_feature_std(v);
    return JobOutput(std::move(result_), std::move(artifact_));
  }

 private:
  using Tree = students::Tree<Space>;

  absl::StatusOr<std::unique_ptr<typename Space::Policy>> FitTree() {
    const auto start = std::chrono::steady_clock::now();
    const students::CartOptions options = CartOptionsFrom(spec_.tree(), Kind::TreeDefaults());
    absl::StatusOr<Tree> tree = Fit<Tree>([&](const Dataset& data, std::span<const double> w) {
      return students::FitCart(data, options, w, &ctx_.cancel);
    });
    if (!tree.ok()) return tree.status();
    if constexpr (!Space::kContinuous) {
      if (spec_.method() == v1::METHOD_TUNE) {
        tree = Tune(*tree);
        if (!tree.ok()) return tree.status();
      }
    }
    return KeepTree(*std::move(tree), start);
  }

  // STUDENT_OBLIQUE: fitted (by behaviour cloning or DAgger / VIPER rounds) unrounded, then its
  // splits rounded once on the dataset's own rows, and how that went recorded.
  absl::StatusOr<std::unique_ptr<typename Space::Policy>> FitOblique() {
    const auto start = std::chrono::steady_clock::now();
    students::ObliqueOptions options =
        ObliqueOptionsFrom(spec_.oblique(), ObliqueDefaults<Space>());
    const bool round = options.round_splits;
    options.round_splits = false;
    absl::StatusOr<Tree> tree = Fit<Tree>([&](const Dataset& data, std::span<const double> w) {
      return students::FitObliqueTree(data, options, w, &ctx_.cancel);
    });
    if (!tree.ok()) return tree.status();
    v1::ObliqueRounding* rounding = result_.mutable_distill()->mutable_oblique_rounding();
    if (round) {
      students::RoundedTree<Space> rounded = students::RoundObliqueSplits(*tree, dataset_.obs);
      int digits = 0;
      for (int d : rounded.digits) digits = std::max(digits, d);
      rounding->set_max_digits(digits);
      rounding->set_changed_rows(rounded.changed_rows);
      tree = std::move(rounded.tree);
    }
    return KeepTree(*std::move(tree), start);
  }

  // A fitted tree of either split type as the job's artifact and summary.
  std::unique_ptr<typename Space::Policy> KeepTree(Tree tree,
                                                   std::chrono::steady_clock::time_point start) {
    v1::DistillResult* r = result_.mutable_distill();
    r->set_fit_seconds(SecondsSince(start));
    artifact_ = tree.ToJson().dump();
    for (double v : tree.FeatureImportances()) r->add_feature_importances(v);
    *r->mutable_tree() = ToProto(tree);
    return std::make_unique<Tree>(std::move(tree));
  }

  absl::StatusOr<std::unique_ptr<typename Space::Policy>> FitLinear() {
    using Linear = typename Kind::Linear;
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<Linear> model = Fit<Linear>(Kind::LinearFitter(spec_, &ctx_.cancel));
    if (!model.ok()) return model.status();
    v1::DistillResult* r = result_.mutable_distill();
    r->set_fit_seconds(SecondsSince(start));
    artifact_ = model->ToJson().dump();
    Kind::AddLinear(*model, spec_, r);
    return std::make_unique<Linear>(*std::move(model));
  }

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

  // `fit` on the dataset (METHOD_BC, METHOD_TUNE), or DAgger/VIPER rounds that call it; the
  // rounds are reported as they finish and recorded in the result.
  template <typename Model>
  absl::StatusOr<Model> Fit(const Fitter<Model>& fit) {
    if (spec_.method() == v1::METHOD_BC || spec_.method() == v1::METHOD_TUNE) {
      return fit(dataset_, {});
    }
    v1::JobMetrics metrics;
    v1::DistillMetrics* progress = metrics.mutable_distill();
    progress->set_iterations(dagger_.iterations);
    const rl::TrainCheckpointing checkpointing = CheckpointingOf(job_, ctx_, "rollout steps");
    auto r = imitation::RunDagger<Model>(
        *teacher_, fit, dagger_, &ctx_.cancel,
        [&](const auto& round) {
          *progress->add_rounds() = ToProto(round);
          ctx_.report(static_cast<double>(round.iteration + 1) / dagger_.iterations, metrics);
        },
        &checkpointing);
    if (!r.ok()) return r.status();
    v1::DistillResult* out = result_.mutable_distill();
    for (const auto& round : r->rounds) *out->add_rounds() = ToProto(round);
    out->set_best_iteration(r->best_iteration);
    out->set_aggregated_rows(r->dataset.size());
    return *std::move(r->best);
  }

  const ArtifactStore& artifacts_;
  const JobRecord& job_;
  const v1::DistillSpec& spec_;
  JobContext& ctx_;
  Dataset dataset_;
  std::unique_ptr<typename Space::Policy> teacher_;  // dagger / viper only
  imitation::DaggerOptions dagger_;
  v1::JobResult result_;
  std::string artifact_;  // the fitted student's JSON
};

}  // namespace

JobKind DistillKind(const ArtifactStore* artifacts) {
  return {.id = JobKindId::kDistill,
          .validate = Validate,
          .run = [artifacts](const JobRecord& job, JobContext& ctx) {
            return OnActionSpace(job.spec.distill().env_id(), [&]<typename Space>(Space) {
              return Distillation<Space>(*artifacts, job, ctx).Run();
            });
          }};
}

}  // namespace xrl::server::jobs
