// Distill jobs (server/jobs/distill.cc), both action kinds: defaults, option and student checks
// naming the field, and the figures of a fitted student recomputed here from the downloaded model
// and dataset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numeric>
#include <vector>

#include "server/jobs/common.h"
#include "server/proto_convert.h"
#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectRefused;
using ::testing::HasSubstr;
using testing::ProtoEquals;
using testing::TrainSpec;
using DistillJobTest = testing::JobKindsTest;

TEST_F(DistillJobTest, DistillFillsItsDefaults) {
  AddReferences();
  const ValidatedSpec tree = Valid(Distill(dataset_.id, v1::STUDENT_TREE));
  const v1::DistillSpec& t = tree.spec.distill();
  EXPECT_EQ(t.dataset(), dataset_.id);
  EXPECT_EQ(t.student(), v1::STUDENT_TREE);
  EXPECT_EQ(t.method(), v1::METHOD_BC);
  EXPECT_TRUE(ProtoEquals(t.tree(), ToProto(students::CartOptions{})));
  EXPECT_EQ(t.tree().max_depth(), 3);
  EXPECT_EQ(t.tree().min_samples_split(), 2);
  EXPECT_EQ(t.tree().min_samples_leaf(), 1);
  EXPECT_EQ(t.tree().criterion(), "gini");
  EXPECT_FALSE(t.tree().merge_same_action_leaves());
  EXPECT_TRUE(t.tree().has_merge_same_action_leaves());
  EXPECT_FALSE(t.has_logreg());
  EXPECT_FALSE(t.has_dagger());
  EXPECT_EQ(t.env_id(), "CartPole-v1");
  EXPECT_EQ(t.teacher(), teacher_.id);
  EXPECT_EQ(tree.refs, (std::vector<std::string>{dataset_.id}));

  const v1::DistillSpec logreg = Valid(Distill(dataset_.id, v1::STUDENT_LOGREG)).spec.distill();
  EXPECT_EQ(logreg.logreg().c(), 1.0);
  EXPECT_FALSE(logreg.logreg().standardize());
  EXPECT_EQ(logreg.logreg().max_iter(), 100);
  EXPECT_EQ(logreg.logreg().tol(), 1e-10);
  EXPECT_FALSE(logreg.has_tree());

  // An uploaded dataset has an environment and no teacher.
  const ValidatedSpec uploaded = Valid(Distill(upload_.id, v1::STUDENT_TREE));
  EXPECT_EQ(uploaded.spec.distill().env_id(), "Acrobot-v1");
  EXPECT_EQ(uploaded.spec.distill().teacher(), "");
  EXPECT_EQ(uploaded.refs, (std::vector<std::string>{upload_.id}));
}

TEST_F(DistillJobTest, DaggerDefaultsComeFromTheCollectJobAndTheTeacher) {
  AddReferences();
  for (const v1::Method method : {v1::METHOD_DAGGER, v1::METHOD_VIPER}) {
    const ValidatedSpec v = Valid(Distill(dataset_.id, v1::STUDENT_TREE, method));
    const v1::DaggerOptions& d = v.spec.distill().dagger();
    EXPECT_EQ(v.spec.distill().method(), method);
    EXPECT_EQ(d.steps_per_iteration(), 1234);  // the collect job's
    EXPECT_EQ(d.rollout_seed(), 777u);
    EXPECT_EQ(d.gamma(), 0.97);  // the teacher's
    EXPECT_EQ(d.iterations(), 10);
    EXPECT_EQ(d.beta_decay(), 0.5);
    EXPECT_EQ(d.eval_episodes(), 100);
    EXPECT_EQ(d.eval_seed(), 50000u);
    EXPECT_EQ(d.seed(), 0u);
    EXPECT_TRUE(d.has_seed());
    EXPECT_EQ(d.q_estimator(), v1::Q_ESTIMATOR_CRITIC);
    EXPECT_EQ(d.horizon(), 20);
    // The rounds ask the teacher: it is referred to as well.
    EXPECT_THAT(v.refs, ::testing::UnorderedElementsAre(dataset_.id, teacher_.id));
  }
  v1::JobSpec spec = Distill(dataset_.id, v1::STUDENT_LOGREG, v1::METHOD_DAGGER);
  spec.mutable_distill()->mutable_dagger()->set_steps_per_iteration(50);
  spec.mutable_distill()->mutable_dagger()->set_q_estimator(v1::Q_ESTIMATOR_ROLLOUT);
  const v1::DaggerOptions d = Valid(spec).spec.distill().dagger();
  EXPECT_EQ(d.steps_per_iteration(), 50);
  EXPECT_EQ(d.q_estimator(), v1::Q_ESTIMATOR_ROLLOUT);
  EXPECT_EQ(d.rollout_seed(), 777u);
}

TEST_F(DistillJobTest, TuneFillsItsDefaults) {
  AddReferences();
  const ValidatedSpec v = Valid(Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_TUNE));
  const v1::DistillSpec& d = v.spec.distill();
  EXPECT_EQ(d.method(), v1::METHOD_TUNE);
  // The defaults are core/tune's (its struct is their one home); the stored spec has them all.
  EXPECT_TRUE(ProtoEquals(d.tune(), ToProto(tune::TuneOptions{})));
  const google::protobuf::Descriptor* options = v1::TuneOptions::descriptor();
  for (int i = 0; i < options->field_count(); ++i) {
    EXPECT_TRUE(v1::TuneOptions::GetReflection()->HasField(d.tune(), options->field(i)))
        << options->field(i)->name();
  }
  EXPECT_TRUE(d.has_tree());
  EXPECT_FALSE(d.has_dagger());
  // Tuning needs no teacher: only the dataset is referred to.
  EXPECT_EQ(v.refs, (std::vector<std::string>{dataset_.id}));
  EXPECT_TRUE(manager().Validate(Distill(upload_.id, v1::STUDENT_TREE, v1::METHOD_TUNE)).ok());

  v1::JobSpec spec = Distill(dataset_.id, v1::STUDENT_LOGREG, v1::METHOD_TUNE);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.method"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_BC);
  spec.mutable_distill()->mutable_tune()->set_budget(5);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.tune"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
  spec.mutable_distill()->mutable_dagger()->set_iterations(2);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.dagger"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
  spec.mutable_distill()->mutable_tune()->set_search_episodes(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"distill.tune", "search_episodes", "1..100000"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
  spec.mutable_distill()->mutable_tune()->set_round_digits(18);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"distill.tune", "round_digits"});
}

TEST_F(DistillJobTest, DistillChoicesThatDoNotFitAreRefused) {
  AddReferences();
  ExpectRefused(Refusal(Distill(dataset_.id, v1::STUDENT_UNSPECIFIED)),
                absl::StatusCode::kInvalidArgument, {"distill.student"});
  v1::JobSpec spec = Distill(dataset_.id, v1::STUDENT_TREE);
  spec.mutable_distill()->mutable_logreg()->set_c(2.0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.logreg"});
  spec = Distill(dataset_.id, v1::STUDENT_LOGREG);
  spec.mutable_distill()->mutable_tree()->set_max_depth(2);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.tree"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_BC);
  spec.mutable_distill()->mutable_dagger()->set_iterations(2);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.dagger"});
  ExpectRefused(Refusal(Distill(upload_.id, v1::STUDENT_TREE, v1::METHOD_VIPER)),
                absl::StatusCode::kInvalidArgument, {"distill.method", "upload"});
}

TEST_F(DistillJobTest, UnknownEnumValuesAreRefused) {
  AddReferences();
  // Proto3 enums are open: a client can send any number.
  ExpectRefused(Refusal(Distill(dataset_.id, v1::STUDENT_TREE, static_cast<v1::Method>(42))),
                absl::StatusCode::kInvalidArgument, {"distill.method"});
  ExpectRefused(Refusal(Distill(dataset_.id, static_cast<v1::Student>(42))),
                absl::StatusCode::kInvalidArgument, {"distill.student"});
  v1::JobSpec spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
  spec.mutable_distill()->mutable_dagger()->set_q_estimator(static_cast<v1::QEstimator>(42));
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.dagger"});
}

TEST_F(DistillJobTest, TheDatasetReferenceIsCheckedWithTheFieldNamed) {
  AddReferences();
  ExpectRefused(Refusal(Distill("", v1::STUDENT_TREE)), absl::StatusCode::kInvalidArgument,
                {"distill.dataset"});
  ExpectRefused(Refusal(Distill(teacher_.id, v1::STUDENT_TREE)), absl::StatusCode::kInvalidArgument,
                {"distill.dataset", "collect or upload"});
  ExpectRefused(Refusal(Distill("j0123456789abcdef", v1::STUDENT_TREE)),
                absl::StatusCode::kNotFound, {"distill.dataset"});
}

TEST_F(DistillJobTest, OptionRangesAreCheckedWithTheProtoFieldPathNamed) {
  AddReferences();
  v1::JobSpec spec = Distill(dataset_.id, v1::STUDENT_TREE);
  spec.mutable_distill()->mutable_tree()->set_max_depth(99);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"distill.tree", "max_depth = 99", "1..32"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE);
  spec.mutable_distill()->mutable_tree()->set_criterion("gain");
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.tree", "gain"});
  spec = Distill(dataset_.id, v1::STUDENT_LOGREG);
  spec.mutable_distill()->mutable_logreg()->set_c(0.0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"distill.logreg"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
  spec.mutable_distill()->mutable_dagger()->set_iterations(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"distill.dagger", "iterations"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE);
  spec.mutable_distill()->mutable_tree()->set_max_depth(99);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("distill.tree.max_depth"));
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
  spec.mutable_distill()->mutable_dagger()->set_iterations(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("distill.dagger.iterations"));
  spec = Distill(dataset_.id, v1::STUDENT_LOGREG);
  spec.mutable_distill()->mutable_logreg()->set_c(0.0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("distill.logreg.c "));
  spec = Distill(dataset_.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
  spec.mutable_distill()->mutable_tune()->set_budget(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("distill.tune.budget"));
}

TEST_F(DistillJobTest, ContinuousStudentChoicesThatDoNotFitAreRefused) {
  v1::JobSpec train = TrainSpec(7, 128, "Pendulum-v1");
  const JobRecord teacher = AddSucceeded(train);
  const JobRecord dataset = AddSucceeded(Collect(teacher.id, 100));
  ExpectRefused(Refusal(Distill(dataset.id, v1::STUDENT_LOGREG)),
                absl::StatusCode::kInvalidArgument, {"distill.student", "STUDENT_LINEAR"});
  ExpectRefused(Refusal(Distill(dataset.id, v1::STUDENT_TREE, v1::METHOD_TUNE)),
                absl::StatusCode::kInvalidArgument, {"distill.method", "METHOD_VIPER"});
  v1::JobSpec gini = Distill(dataset.id, v1::STUDENT_TREE);
  gini.mutable_distill()->mutable_tree()->set_criterion("gini");
  ExpectRefused(Refusal(gini), absl::StatusCode::kInvalidArgument,
                {"distill.tree.criterion", "squared_error"});
  v1::JobSpec deep = Distill(dataset.id, v1::STUDENT_TREE);
  deep.mutable_distill()->mutable_tree()->set_max_depth(40);
  ExpectRefused(Refusal(deep), absl::StatusCode::kInvalidArgument,
                {"distill.tree.max_depth = 40", "1..32"});
  v1::JobSpec negative = Distill(dataset.id, v1::STUDENT_LINEAR);
  negative.mutable_distill()->mutable_linear()->set_alpha(-1.0);
  ExpectRefused(Refusal(negative), absl::StatusCode::kInvalidArgument, {"distill.linear.alpha"});
  AddReferences();  // a discrete collect job
  ExpectRefused(Refusal(Distill(dataset_.id, v1::STUDENT_LINEAR)),
                absl::StatusCode::kInvalidArgument,
                {"distill.student", "STUDENT_LINEAR is for continuous-action datasets"});
}

TEST_F(DistillJobTest, ObliqueStudentsFillTheirDefaultsAndNameBadOptions) {
  AddReferences();
  const v1::DistillSpec oblique = Valid(Distill(dataset_.id, v1::STUDENT_OBLIQUE)).spec.distill();
  EXPECT_TRUE(ProtoEquals(oblique.oblique(), ToProto(students::ObliqueOptions{})));
  EXPECT_EQ(oblique.oblique().max_split_features(), 2);
  EXPECT_FALSE(oblique.has_tree());
  v1::JobSpec wide = Distill(dataset_.id, v1::STUDENT_OBLIQUE);
  wide.mutable_distill()->mutable_oblique()->set_max_split_features(5);
  ExpectRefused(Refusal(wide), absl::StatusCode::kInvalidArgument,
                {"distill.oblique", "max_split_features = 5", "1..4"});
  v1::JobSpec mixed = Distill(dataset_.id, v1::STUDENT_TREE);
  mixed.mutable_distill()->mutable_oblique()->set_max_depth(2);
  ExpectRefused(Refusal(mixed), absl::StatusCode::kInvalidArgument,
                {"distill.oblique", "only for a STUDENT_OBLIQUE student"});
  ExpectRefused(Refusal(Distill(dataset_.id, v1::STUDENT_OBLIQUE, v1::METHOD_TUNE)),
                absl::StatusCode::kInvalidArgument, {"distill.method", "METHOD_TUNE"});
  // A continuous-action dataset takes the regression criterion by default.
  const JobRecord teacher = AddSucceeded(TrainSpec(7, 128, "Pendulum-v1"));
  const JobRecord dataset = AddSucceeded(Collect(teacher.id, 100));
  EXPECT_EQ(Valid(Distill(dataset.id, v1::STUDENT_OBLIQUE)).spec.distill().oblique().criterion(),
            "squared_error");
}

// The population standard deviation of every feature of `rows` (n x obs_dim, row-major).
std::vector<double> PopulationStd(const std::vector<float>& rows, int obs_dim) {
  const size_t n = rows.size() / obs_dim;
  std::vector<double> out;
  for (int j = 0; j < obs_dim; ++j) {
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) sum += rows[i * obs_dim + j];
    const double mean = sum / n;
    double squares = 0.0;
    for (size_t i = 0; i < n; ++i) squares += std::pow(rows[i * obs_dim + j] - mean, 2);
    out.push_back(std::sqrt(squares / n));
  }
  return out;
}

void ExpectFeatureStd(const v1::DistillResult& r, const std::vector<float>& rows, int obs_dim) {
  const std::vector<double> expected = PopulationStd(rows, obs_dim);
  ASSERT_EQ(r.feature_std_size(), obs_dim);
  for (int j = 0; j < obs_dim; ++j) EXPECT_NEAR(r.feature_std(j), expected[j], 1e-9) << j;
}

// CartPole-v1: a small teacher, 500 collected rows, a depth-2 tree and a logistic regression.
// train_accuracy is the share of the dataset's rows where the downloaded student acts as the
// teacher did; feature_std the dataset's.
TEST_F(DistillJobTest, TrainAccuracyIsTheStudentsAgreementWithTheDataset) {
  v1::JobSpec train = TrainSpec(11, 2048);
  train.mutable_train()->mutable_config()->set_num_envs(4);
  train.mutable_train()->mutable_config()->set_n_steps(64);
  const JobRecord teacher = Run(train);
  const JobRecord collect = Run(Collect(teacher.id, 500));
  v1::JobSpec tree = Distill(collect.id, v1::STUDENT_TREE);
  tree.mutable_distill()->mutable_tree()->set_max_depth(2);
  absl::StatusOr<data::Dataset> dataset = jobs::LoadDataset(*artifacts_, collect.id);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  for (const JobRecord& job : {Run(tree), Run(Distill(collect.id, v1::STUDENT_LOGREG))}) {
    absl::StatusOr<std::unique_ptr<rl::Policy>> student = jobs::LoadPolicy(*artifacts_, job.id);
    ASSERT_TRUE(student.ok()) << student.status();
    int same = 0;
    for (int i = 0; i < dataset->size(); ++i) {
      same += (*student)->Act(dataset->row(i)) == dataset->actions[i];
    }
    const double expected = static_cast<double>(same) / dataset->size();
    const v1::DistillResult& r = job.result.distill();
    EXPECT_DOUBLE_EQ(r.train_accuracy(), expected) << job.id;
    EXPECT_GT(expected, 0.5) << "a student no better than a coin: the check shows little";
    EXPECT_FALSE(r.has_train_mae() || r.has_train_r_squared());
    ExpectFeatureStd(r, dataset->obs, dataset->obs_dim);
  }
}

// Pendulum-v1: a tiny Gaussian teacher, 300 rows, a depth-2 regression tree and a ridge student.
// train_mae / train_r_squared are the downloaded student's (clipped) actions against the
// dataset's: the mean absolute difference over rows and components, and scikit-learn's r2_score
// (per component 1 - SS_res / SS_tot, averaged).
TEST_F(DistillJobTest, ContinuousFitFiguresAreTheStudentsMaeAndRSquaredOnTheDataset) {
  v1::JobSpec train = TrainSpec(7, 128, "Pendulum-v1");
  train.mutable_train()->mutable_config()->set_num_envs(2);
  train.mutable_train()->mutable_config()->set_n_steps(64);
  const JobRecord teacher = Run(train);
  const JobRecord collect = Run(Collect(teacher.id, 300));
  absl::StatusOr<data::ContinuousDataset> dataset =
      jobs::LoadDataset<rl::Box>(*artifacts_, collect.id);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const int n = dataset->size();
  const int dims = dataset->action_dim;
  ASSERT_EQ(n, 300);
  v1::JobSpec tree = Distill(collect.id, v1::STUDENT_TREE);
  tree.mutable_distill()->mutable_tree()->set_max_depth(2);
  v1::JobSpec linear = Distill(collect.id, v1::STUDENT_LINEAR);
  linear.mutable_distill()->mutable_linear()->set_alpha(0.5);
  for (const JobRecord& job : {Run(tree), Run(linear)}) {
    absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> student =
        jobs::LoadPolicy<rl::Box>(*artifacts_, job.id);
    ASSERT_TRUE(student.ok()) << student.status();
    std::vector<float> predicted(static_cast<size_t>(n) * dims);
    for (int i = 0; i < n; ++i) {
      (*student)->Act(dataset->row(i), std::span<float>(predicted).subspan(i * dims, dims));
    }
    double abs_sum = 0.0;
    double r_squared = 0.0;
    for (int k = 0; k < dims; ++k) {
      double mean = 0.0;
      for (int i = 0; i < n; ++i) mean += dataset->actions[i * dims + k];
      mean /= n;
      double ss_res = 0.0, ss_tot = 0.0;
      for (int i = 0; i < n; ++i) {
        const double y = dataset->actions[i * dims + k];
        const double e = y - predicted[i * dims + k];
        abs_sum += std::abs(e);
        ss_res += e * e;
        ss_tot += (y - mean) * (y - mean);
      }
      ASSERT_GT(ss_tot, 0.0) << "the teacher's actions vary";
      r_squared += 1.0 - ss_res / ss_tot;
    }
    const v1::DistillResult& r = job.result.distill();
    ASSERT_TRUE(r.has_train_mae() && r.has_train_r_squared()) << job.id;
    EXPECT_NEAR(r.train_mae(), abs_sum / (static_cast<double>(n) * dims), 1e-9) << job.id;
    EXPECT_NEAR(r.train_r_squared(), r_squared / dims, 1e-9) << job.id;
    EXPECT_EQ(r.train_accuracy(), 0.0);
    ExpectFeatureStd(r, dataset->obs, dataset->obs_dim);
  }
}

// VIPER for continuous actions: the Gaussian teacher's critic weights the states; the job
// runs its rounds and records the method.
TEST_F(DistillJobTest, ViperDistillsWithTheGaussianTeachersCritic) {
  v1::JobSpec train = TrainSpec(7, 128, "Pendulum-v1");
  train.mutable_train()->mutable_config()->set_num_envs(2);
  train.mutable_train()->mutable_config()->set_n_steps(64);
  const JobRecord teacher = Run(train);
  const JobRecord dataset = Run(Collect(teacher.id, 200));
  v1::JobSpec viper = Distill(dataset.id, v1::STUDENT_TREE, v1::METHOD_VIPER);
  viper.mutable_distill()->mutable_tree()->set_max_depth(2);
  viper.mutable_distill()->mutable_dagger()->set_iterations(2);
  viper.mutable_distill()->mutable_dagger()->set_steps_per_iteration(100);
  viper.mutable_distill()->mutable_dagger()->set_eval_episodes(1);
  const JobRecord done = Run(viper);
  ASSERT_EQ(done.state, v1::SUCCEEDED) << done.error;
  EXPECT_EQ(done.result.distill().method(), v1::METHOD_VIPER);
  EXPECT_EQ(done.result.distill().rounds_size(), 2);
  EXPECT_EQ(done.result.distill().aggregated_rows(), 200);
}

}  // namespace
}  // namespace xrl::server
