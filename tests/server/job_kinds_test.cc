// The real job kinds (server/jobs/) on a real manager: validation fills every default and names
// the bad field; a small train -> collect -> distill -> evaluate chain end to end.
#include "server/jobs/job_kinds.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <optional>

#include "core/rl/ppo_config.h"
#include "server/artifact_service.h"
#include "server/auth.h"
#include "server/proto_convert.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using google::protobuf::util::MessageDifferencer;
using testing::AwaitDone;
using testing::AwaitTrue;
using ::testing::HasSubstr;
using testing::ProtoEquals;
using testing::TrainSpec;

class JobKindsTest : public testing::JobTest {
 protected:
  void SetUp() override {
    testing::JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
    }).KeepUntilTearDown();
  }

  // The spec as its kind normalises it; the test fails if it is refused.
  ValidatedSpec Valid(const v1::JobSpec& spec) {
    absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
    EXPECT_TRUE(v.ok()) << v.status() << "\n" << spec.DebugString();
    return v.ok() ? *v : ValidatedSpec{};
  }
  // A SUCCEEDED job with the normalised `spec` (and no artifact), for references to it.
  JobRecord AddSucceeded(const v1::JobSpec& spec) {
    return Store(spec.has_upload() ? ValidatedSpec{spec, {}} : Valid(spec), v1::SUCCEEDED);
  }
  JobRecord Store(const ValidatedSpec& spec, v1::JobState state) {
    JobRecord job;
    job.id = NewJobId();
    job.kind = *JobKindOf(spec.spec);
    job.spec = spec.spec;
    job.state = state;
    job.version = 1;
    absl::StatusOr<JobRecord> stored = store_->Insert(job, spec.refs, 0, std::nullopt);
    EXPECT_TRUE(stored.ok()) << stored.status();
    return stored.ok() ? *stored : JobRecord{};
  }
  // The status of validating `spec` (OK when accepted).
  absl::Status Refusal(const v1::JobSpec& spec) { return manager().Validate(spec).status(); }

  // A train job (its spec normalised with the teacher's gamma overridden to 0.97), its collect job
  // (1234 steps, seed 777), and an upload.
  void AddReferences() {
    v1::JobSpec train = TrainSpec(3);
    train.mutable_train()->mutable_config()->set_gamma(0.97);
    teacher_ = AddSucceeded(train);
    v1::JobSpec collect;
    collect.mutable_collect()->set_teacher(teacher_.id);
    collect.mutable_collect()->set_steps(1234);
    collect.mutable_collect()->set_seed(777);
    dataset_ = AddSucceeded(collect);
    v1::JobSpec upload;
    upload.mutable_upload()->set_env_id("Acrobot-v1");
    upload.mutable_upload()->set_bytes(100);
    upload_ = AddSucceeded(upload);
  }

  v1::JobSpec Distill(const std::string& dataset, v1::Student student,
                      v1::Method method = v1::METHOD_UNSPECIFIED) {
    v1::JobSpec spec;
    spec.mutable_distill()->set_dataset(dataset);
    spec.mutable_distill()->set_student(student);
    spec.mutable_distill()->set_method(method);
    return spec;
  }
  v1::JobSpec Evaluate(const std::string& policy, int episodes = 0) {
    v1::JobSpec spec;
    spec.mutable_evaluate()->set_policy(policy);
    if (episodes > 0) spec.mutable_evaluate()->set_episodes(episodes);
    return spec;
  }
  v1::JobSpec Collect(const std::string& teacher, std::optional<int> steps = std::nullopt) {
    v1::JobSpec spec;
    spec.mutable_collect()->set_teacher(teacher);
    if (steps.has_value()) spec.mutable_collect()->set_steps(*steps);
    return spec;
  }

  // Submits `spec` and waits until it has SUCCEEDED.
  JobRecord Run(const v1::JobSpec& spec) {
    absl::StatusOr<JobRecord> job = manager().Submit(spec);
    EXPECT_TRUE(job.ok()) << job.status() << "\n" << spec.DebugString();
    if (!job.ok()) return {};
    const JobRecord done = AwaitDone(manager(), job->id);
    EXPECT_EQ(done.state, v1::SUCCEEDED) << done.error << "\n" << spec.DebugString();
    return done;
  }

  JobRecord teacher_, dataset_, upload_;
};

// Expects `status` to be `code` with every one of `parts` in its message.
void ExpectRefused(const absl::Status& status, absl::StatusCode code,
                   std::initializer_list<const char*> parts) {
  EXPECT_EQ(status.code(), code) << status;
  for (const char* part : parts) {
    EXPECT_THAT(std::string(status.message()), HasSubstr(part)) << status;
  }
}

TEST_F(JobKindsTest, TrainFillsTheCompleteConfiguration) {
  const ValidatedSpec v = Valid(TrainSpec(3));
  EXPECT_TRUE(v.refs.empty());
  const v1::TrainSpec& train = v.spec.train();
  EXPECT_EQ(train.env_id(), "CartPole-v1");
  EXPECT_EQ(train.seed(), 3u);
  EXPECT_EQ(train.timesteps(), 100000);  // the preset's
  EXPECT_TRUE(ProtoEquals(train.config(), ToProto(*rl::PpoPreset("CartPole-v1"))));

  v1::JobSpec spec = TrainSpec(4, 0, "MountainCar-v0");
  spec.mutable_train()->mutable_config()->set_n_steps(16);
  spec.mutable_train()->mutable_config()->set_gamma(0.95);
  const v1::TrainSpec car = Valid(spec).spec.train();
  EXPECT_EQ(car.timesteps(), 1000000);
  rl::PpoConfig expected = *rl::PpoPreset("MountainCar-v0");
  expected.n_steps = 16;
  expected.gamma = 0.95;
  EXPECT_TRUE(ProtoEquals(car.config(), ToProto(expected)));
  EXPECT_EQ(Valid(TrainSpec(4, 777)).spec.train().timesteps(), 777);
}

TEST_F(JobKindsTest, TrainErrorsNameTheField) {
  ExpectRefused(Refusal(TrainSpec(1, 0, "")), absl::StatusCode::kInvalidArgument,
                {"train.env_id", "required"});
  ExpectRefused(Refusal(TrainSpec(1, 0, "Pong-v5")), absl::StatusCode::kInvalidArgument,
                {"train.env_id", "Pong-v5"});
  v1::JobSpec spec = TrainSpec(1);
  spec.mutable_train()->set_timesteps(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "timesteps"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_gamma(2.0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "gamma", "(0, 1]"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_batch_size(100000);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "batch_size"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_activation("sigmoid");
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "activation"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->add_hidden(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "hidden"});
}

TEST_F(JobKindsTest, CollectFillsItsDefaultsAndRefersToTheTeacher) {
  AddReferences();
  const ValidatedSpec v = Valid(Collect(teacher_.id));
  const v1::CollectSpec& c = v.spec.collect();
  EXPECT_EQ(c.teacher(), teacher_.id);
  EXPECT_EQ(c.steps(), 10000);
  EXPECT_EQ(c.seed(), 20000u);
  EXPECT_EQ(c.env_id(), "CartPole-v1");
  EXPECT_EQ(v.refs, (std::vector<std::string>{teacher_.id}));
  // Output-only fields of a submission are replaced.
  v1::JobSpec spec = Collect(teacher_.id, 5);
  spec.mutable_collect()->set_env_id("Acrobot-v1");
  spec.mutable_collect()->set_seed(0);
  const v1::CollectSpec given = Valid(spec).spec.collect();
  EXPECT_EQ(given.env_id(), "CartPole-v1");
  EXPECT_EQ(given.steps(), 5);
  EXPECT_TRUE(given.has_seed());
  EXPECT_EQ(given.seed(), 0u);  // a set seed is kept, even 0
}

TEST_F(JobKindsTest, ReferencesAreCheckedWithTheFieldNamed) {
  AddReferences();
  ExpectRefused(Refusal(Collect("")), absl::StatusCode::kInvalidArgument,
                {"collect.teacher", "required"});
  ExpectRefused(Refusal(Collect("../../etc/passwd")), absl::StatusCode::kInvalidArgument,
                {"collect.teacher"});
  ExpectRefused(Refusal(Collect("j0123456789abcdef")), absl::StatusCode::kNotFound,
                {"collect.teacher"});
  ExpectRefused(Refusal(Collect(dataset_.id)), absl::StatusCode::kInvalidArgument,
                {"collect.teacher", "collect job"});
  // (Stored as RUNNING: a QUEUED one would be claimed and run.)
  const JobRecord running = Store(Valid(TrainSpec(9)), v1::RUNNING);
  ExpectRefused(Refusal(Collect(running.id)), absl::StatusCode::kFailedPrecondition,
                {"collect.teacher", "RUNNING"});
  const JobRecord failed = Store(Valid(TrainSpec(9)), v1::FAILED);
  ExpectRefused(Refusal(Collect(failed.id)), absl::StatusCode::kFailedPrecondition,
                {"collect.teacher", "FAILED"});
  ExpectRefused(Refusal(Evaluate("")), absl::StatusCode::kInvalidArgument, {"evaluate.policy"});
  ExpectRefused(Refusal(Evaluate(dataset_.id)), absl::StatusCode::kInvalidArgument,
                {"evaluate.policy", "train or import or distill"});
  ExpectRefused(Refusal(Distill("", v1::STUDENT_TREE)), absl::StatusCode::kInvalidArgument,
                {"distill.dataset"});
  ExpectRefused(Refusal(Distill(teacher_.id, v1::STUDENT_TREE)), absl::StatusCode::kInvalidArgument,
                {"distill.dataset", "collect or upload"});
  ExpectRefused(Refusal(Distill("j0123456789abcdef", v1::STUDENT_TREE)),
                absl::StatusCode::kNotFound, {"distill.dataset"});
}

TEST_F(JobKindsTest, OptionRangesAreCheckedWithTheFieldNamed) {
  AddReferences();
  ExpectRefused(Refusal(Collect(teacher_.id, -1)), absl::StatusCode::kInvalidArgument,
                {"collect", "steps", "1..10000000"});
  v1::JobSpec spec = Collect(teacher_.id, 10000001);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"collect", "steps"});
  spec = Evaluate(teacher_.id);
  spec.mutable_evaluate()->set_episodes(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"evaluate", "episodes", "1..100000"});
  spec = Distill(dataset_.id, v1::STUDENT_TREE);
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
}

// The field a message names is the proto field's path, as the submitted spec spells it.
TEST_F(JobKindsTest, OptionErrorsNameTheProtoFieldPath) {
  AddReferences();
  EXPECT_THAT(std::string(Refusal(Collect(teacher_.id, -1)).message()), HasSubstr("collect.steps"));
  v1::JobSpec spec = Evaluate(teacher_.id);
  spec.mutable_evaluate()->set_episodes(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("evaluate.episodes"));
  spec = TrainSpec(1);
  spec.mutable_train()->set_timesteps(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("train.timesteps"));
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_gamma(2.0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("train.config.gamma"));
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

TEST_F(JobKindsTest, DistillFillsItsDefaults) {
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

TEST_F(JobKindsTest, DaggerDefaultsComeFromTheCollectJobAndTheTeacher) {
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

TEST_F(JobKindsTest, TuneFillsItsDefaults) {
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

TEST_F(JobKindsTest, DistillChoicesThatDoNotFitAreRefused) {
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

TEST_F(JobKindsTest, UnknownEnumValuesAreRefused) {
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

TEST_F(JobKindsTest, EvaluateFillsItsDefaults) {
  AddReferences();
  const ValidatedSpec teacher = Valid(Evaluate(teacher_.id));
  const v1::EvaluateSpec& e = teacher.spec.evaluate();
  EXPECT_EQ(e.policy(), teacher_.id);
  EXPECT_EQ(e.episodes(), 100);
  EXPECT_EQ(e.seed(), 10000u);
  EXPECT_EQ(e.env_id(), "CartPole-v1");
  EXPECT_EQ(e.teacher(), "");
  EXPECT_EQ(teacher.refs, (std::vector<std::string>{teacher_.id}));

  // A distilled student is measured against its teacher, which it then refers to as well.
  const JobRecord student = AddSucceeded(Distill(dataset_.id, v1::STUDENT_TREE));
  const ValidatedSpec s = Valid(Evaluate(student.id, 3));
  EXPECT_EQ(s.spec.evaluate().episodes(), 3);
  EXPECT_EQ(s.spec.evaluate().teacher(), teacher_.id);
  EXPECT_EQ(s.spec.evaluate().env_id(), "CartPole-v1");
  EXPECT_THAT(s.refs, ::testing::UnorderedElementsAre(student.id, teacher_.id));
  // One distilled from an upload has no teacher.
  const JobRecord uploaded = AddSucceeded(Distill(upload_.id, v1::STUDENT_LOGREG));
  const v1::EvaluateSpec u = Valid(Evaluate(uploaded.id)).spec.evaluate();
  EXPECT_EQ(u.teacher(), "");
  EXPECT_EQ(u.env_id(), "Acrobot-v1");
}

TEST_F(JobKindsTest, UploadsCannotBeSubmitted) {
  v1::JobSpec upload;
  upload.mutable_upload()->set_env_id("CartPole-v1");
  ExpectRefused(manager().Submit(upload).status(), absl::StatusCode::kInvalidArgument, {"upload"});
  ExpectRefused(manager().Submit(v1::JobSpec()).status(), absl::StatusCode::kInvalidArgument,
                {"spec"});
}

// What one chain of small jobs produced.
struct Chain {
  JobRecord train, collect, tree, logreg, dagger, tuned, eval_tree, eval_logreg, eval_teacher;
};

// Train CartPole-v1 on 2048 steps (rollouts of 4 x 64), collect 500 steps, distill a depth-2
// tree, a logistic regression, a 2-round DAgger tree and a return-tuned tree (3 search episodes,
// 30 evaluations), and evaluate the first two and the teacher over 3 episodes.
class JobKindsEndToEndTest : public JobKindsTest {
 protected:
  Chain RunChain() {
    Chain c;
    v1::JobSpec train = TrainSpec(11, 2048);
    train.mutable_train()->mutable_config()->set_num_envs(4);
    train.mutable_train()->mutable_config()->set_n_steps(64);
    train.mutable_train()->mutable_config()->set_n_epochs(4);
    c.train = Run(train);
    c.collect = Run(Collect(c.train.id, 500));
    v1::JobSpec tree = Distill(c.collect.id, v1::STUDENT_TREE);
    tree.mutable_distill()->mutable_tree()->set_max_depth(2);
    c.tree = Run(tree);
    c.logreg = Run(Distill(c.collect.id, v1::STUDENT_LOGREG));
    v1::JobSpec dagger = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
    dagger.mutable_distill()->mutable_tree()->set_max_depth(2);
    dagger.mutable_distill()->mutable_dagger()->set_iterations(2);
    dagger.mutable_distill()->mutable_dagger()->set_steps_per_iteration(250);
    dagger.mutable_distill()->mutable_dagger()->set_eval_episodes(2);
    c.dagger = Run(dagger);
    v1::JobSpec tuned = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
    tuned.mutable_distill()->mutable_tree()->set_max_depth(2);
    tuned.mutable_distill()->mutable_tune()->set_search_episodes(3);
    tuned.mutable_distill()->mutable_tune()->set_budget(30);
    c.tuned = Run(tuned);
    c.eval_tree = Run(Evaluate(c.tree.id, 3));
    c.eval_logreg = Run(Evaluate(c.logreg.id, 3));
    c.eval_teacher = Run(Evaluate(c.train.id, 3));
    return c;
  }
};

void ExpectEpisodes(const v1::EvaluateResult& e, int episodes) {
  EXPECT_EQ(e.episodes(), episodes);
  ASSERT_EQ(e.returns_size(), episodes);
  ASSERT_EQ(e.lengths_size(), episodes);
  EXPECT_EQ(e.reward_threshold(), 475.0);
  for (int i = 0; i < episodes; ++i) {
    EXPECT_GE(e.returns(i), 8.0);  // a CartPole episode never ends before step 8
    EXPECT_LE(e.returns(i), 500.0);
    EXPECT_EQ(e.returns(i), e.lengths(i));  // reward 1 per step
  }
  EXPECT_GE(e.mean_return(), e.min_return());
  EXPECT_LE(e.mean_return(), e.max_return());
  EXPECT_EQ(e.solved(), e.mean_return() >= 475.0);
}

TEST_F(JobKindsEndToEndTest, TrainCollectDistillEvaluate) {
  const Chain c = RunChain();
  const v1::TrainResult& train = c.train.result.train();
  EXPECT_EQ(train.teacher(), c.train.id);
  EXPECT_EQ(train.env_id(), "CartPole-v1");
  EXPECT_EQ(train.timesteps(), 2048);
  EXPECT_EQ(train.curve_size(), 8);  // one point per rollout of 256 steps
  EXPECT_EQ(train.curve(7).timesteps(), 2048);
  EXPECT_GT(train.wall_seconds(), 0.0);
  EXPECT_EQ(c.train.metrics.train().total_timesteps(), 2048);
  EXPECT_TRUE(artifacts_->ReadBytes(c.train.id).ok());

  const v1::DatasetResult& data = c.collect.result.collect();
  EXPECT_EQ(data.dataset(), c.collect.id);
  EXPECT_EQ(data.rows(), 500);
  ASSERT_EQ(data.class_counts_size(), 2);
  EXPECT_EQ(data.class_counts(0) + data.class_counts(1), 500);
  EXPECT_GE(data.episodes(), 1);
  EXPECT_EQ(c.collect.spec.collect().seed(), 20000u);

  const v1::DistillResult& tree = c.tree.result.distill();
  EXPECT_EQ(tree.model(), c.tree.id);
  EXPECT_EQ(tree.student(), v1::STUDENT_TREE);
  EXPECT_EQ(tree.method(), v1::METHOD_BC);
  ASSERT_TRUE(tree.has_tree());
  EXPECT_LE(tree.tree().n_leaves(), 4);
  EXPECT_LE(tree.tree().depth(), 2);
  EXPECT_EQ(tree.tree().env_id(), "CartPole-v1");
  EXPECT_EQ(tree.tree().nodes_size(), 2 * tree.tree().n_leaves() - 1);
  EXPECT_FALSE(tree.tree().nodes(0).action_name().empty());
  ASSERT_EQ(tree.feature_importances_size(), 4);
  const double total =
      std::accumulate(tree.feature_importances().begin(), tree.feature_importances().end(), 0.0);
  EXPECT_TRUE(total == 0.0 || std::abs(total - 1.0) < 1e-9) << total;
  EXPECT_GE(tree.train_accuracy(), 0.0);
  EXPECT_LE(tree.train_accuracy(), 1.0);
  EXPECT_EQ(tree.rounds_size(), 0);

  const v1::DistillResult& logreg = c.logreg.result.distill();
  ASSERT_TRUE(logreg.has_logreg());
  EXPECT_EQ(logreg.logreg().rows_size(), 1);  // CartPole has two actions
  EXPECT_EQ(logreg.logreg().rows(0).weights_size(), 4);
  EXPECT_EQ(logreg.feature_importances_size(), 4);

  const v1::DistillResult& dagger = c.dagger.result.distill();
  EXPECT_EQ(dagger.method(), v1::METHOD_DAGGER);
  ASSERT_EQ(dagger.rounds_size(), 2);
  EXPECT_EQ(dagger.aggregated_rows(), 500);
  EXPECT_EQ(dagger.rounds(1).rows(), 500);
  EXPECT_GE(dagger.best_iteration(), 0);
  EXPECT_LT(dagger.best_iteration(), 2);
  EXPECT_EQ(c.dagger.metrics.distill().rounds_size(), 2);  // reported as it ran
  EXPECT_EQ(c.dagger.metrics.distill().iterations(), 2);

  const v1::DistillResult& tuned = c.tuned.result.distill();
  EXPECT_EQ(tuned.method(), v1::METHOD_TUNE);
  ASSERT_TRUE(tuned.has_tune());
  ASSERT_TRUE(tuned.has_tree());
  EXPECT_GE(tuned.tune().search_return(), tuned.tune().start_search_return());
  EXPECT_LE(tuned.tune().evaluations(), 30);
  EXPECT_GT(tuned.tune().evaluations(), 0);
  // CartPole-v1: the imitation tree is the only start.
  EXPECT_EQ(tuned.tune().start(), "imitation");
  ASSERT_EQ(tuned.tune().starts_size(), 1);
  EXPECT_EQ(tuned.tune().starts(0).search_return(), tuned.tune().search_return());
  // The start is the behaviour-cloning tree of the same depth: the bc job's tree.
  EXPECT_EQ(tuned.tune().start_tree().nodes_size(), tree.tree().nodes_size());
  for (int i = 0; i < tree.tree().nodes_size(); ++i) {
    EXPECT_EQ(tuned.tune().start_tree().nodes(i).threshold(), tree.tree().nodes(i).threshold());
  }
  EXPECT_EQ(tuned.tree().nodes_size(), tree.tree().nodes_size());  // same structure
  EXPECT_TRUE(c.tuned.metrics.distill().has_tune());
  for (const JobRecord* d : {&c.tree, &c.logreg, &c.dagger, &c.tuned}) {
    EXPECT_EQ(d->result.distill().feature_std_size(), 4) << d->id;
  }

  for (const JobRecord* e : {&c.eval_tree, &c.eval_logreg}) {
    ExpectEpisodes(e->result.evaluate(), 3);
    ASSERT_TRUE(e->result.evaluate().has_fidelity());
    EXPECT_GE(e->result.evaluate().fidelity(), 0.0);
    EXPECT_LE(e->result.evaluate().fidelity(), 1.0);
    EXPECT_EQ(e->spec.evaluate().teacher(), c.train.id);
  }
  ExpectEpisodes(c.eval_teacher.result.evaluate(), 3);
  EXPECT_FALSE(c.eval_teacher.result.evaluate().has_fidelity());

  // Everything that refers to the teacher keeps it.
  EXPECT_EQ(manager().Delete(c.train.id).code(), absl::StatusCode::kFailedPrecondition);
}

// Equal results, except for ids and timings.
::testing::AssertionResult SameResult(const v1::JobResult& a, const v1::JobResult& b) {
  MessageDifferencer diff;
  std::string report;
  diff.ReportDifferencesToString(&report);
  const google::protobuf::Descriptor* train = v1::TrainResult::descriptor();
  const google::protobuf::Descriptor* data = v1::DatasetResult::descriptor();
  const google::protobuf::Descriptor* distill = v1::DistillResult::descriptor();
  for (const google::protobuf::FieldDescriptor* f :
       {train->FindFieldByName("teacher"), train->FindFieldByName("wall_seconds"),
        data->FindFieldByName("dataset"), distill->FindFieldByName("model"),
        distill->FindFieldByName("fit_seconds"),
        v1::TuneFigures::descriptor()->FindFieldByName("wall_seconds"),
        v1::TuneStart::descriptor()->FindFieldByName("seconds")}) {
    diff.IgnoreField(f);
  }
  if (diff.Compare(a, b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << report;
}

TEST_F(JobKindsEndToEndTest, TheSameSeedGivesTheSameResults) {
  const Chain a = RunChain();
  const Chain b = RunChain();
  EXPECT_TRUE(SameResult(a.train.result, b.train.result));
  EXPECT_TRUE(SameResult(a.collect.result, b.collect.result));
  EXPECT_TRUE(SameResult(a.tree.result, b.tree.result));
  EXPECT_TRUE(SameResult(a.logreg.result, b.logreg.result));
  EXPECT_TRUE(SameResult(a.dagger.result, b.dagger.result));
  EXPECT_TRUE(SameResult(a.tuned.result, b.tuned.result));
  EXPECT_TRUE(SameResult(a.eval_tree.result, b.eval_tree.result));
  EXPECT_TRUE(SameResult(a.eval_logreg.result, b.eval_logreg.result));
  EXPECT_TRUE(SameResult(a.eval_teacher.result, b.eval_teacher.result));
  // The artifacts themselves, byte for byte.
  EXPECT_EQ(*artifacts_->ReadBytes(a.train.id), *artifacts_->ReadBytes(b.train.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.collect.id), *artifacts_->ReadBytes(b.collect.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.tree.id), *artifacts_->ReadBytes(b.tree.id));
  // And a different seed trains another teacher.
  v1::JobSpec other = TrainSpec(12, 2048);
  other.mutable_train()->mutable_config()->set_num_envs(4);
  other.mutable_train()->mutable_config()->set_n_steps(64);
  other.mutable_train()->mutable_config()->set_n_epochs(4);
  EXPECT_NE(*artifacts_->ReadBytes(Run(other).id), *artifacts_->ReadBytes(a.train.id));
}

TEST_F(JobKindsTest, ARunningTrainingStopsWhenCancelled) {
  const absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(5, 100000000));
  ASSERT_TRUE(job.ok()) << job.status();
  ASSERT_TRUE(AwaitTrue([&] { return manager().Get(job->id)->progress > 0.0; }));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(manager().Cancel(job->id).ok());
  const JobRecord done = AwaitDone(manager(), job->id);
  EXPECT_EQ(done.state, v1::CANCELLED);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  EXPECT_FALSE(artifacts_->ReadBytes(job->id).ok());  // no artifact for a cancelled job
}

TEST_F(JobKindsTest, TrainOfAContinuousEnvironmentFillsTheGaussianPreset) {
  const ValidatedSpec v = Valid(TrainSpec(3, 0, "Pendulum-v1"));
  const v1::TrainSpec& train = v.spec.train();
  EXPECT_EQ(train.timesteps(), 100000);
  const v1::PpoOverrides& c = train.config();
  EXPECT_EQ(c.num_envs(), 4);
  EXPECT_EQ(c.n_steps(), 1024);
  EXPECT_EQ(c.gamma(), 0.9);
  ASSERT_TRUE(c.has_use_sde());
  EXPECT_TRUE(c.use_sde());
  EXPECT_EQ(c.sde_sample_freq(), 4);
  EXPECT_EQ(c.log_std_init(), 0.0);
  EXPECT_TRUE(c.ortho_init());
  const ValidatedSpec car = Valid(TrainSpec(3, 0, "MountainCarContinuous-v0"));
  EXPECT_EQ(car.spec.train().config().log_std_init(), -3.29);
  EXPECT_FALSE(car.spec.train().config().ortho_init());
  EXPECT_EQ(car.spec.train().config().eval_interval(), 1000);
  // The discrete path stores no Gaussian field.
  const ValidatedSpec discrete_spec = Valid(TrainSpec(3));
  const v1::PpoOverrides& discrete = discrete_spec.spec.train().config();
  EXPECT_FALSE(discrete.has_use_sde() || discrete.has_log_std_init() ||
               discrete.has_sde_sample_freq() || discrete.has_ortho_init());
}

TEST_F(JobKindsTest, GaussianFieldsAreCheckedAndRefusedForDiscreteEnvironments) {
  v1::JobSpec sde_for_discrete = TrainSpec(1);
  sde_for_discrete.mutable_train()->mutable_config()->set_use_sde(true);
  ExpectRefused(Refusal(sde_for_discrete), absl::StatusCode::kInvalidArgument,
                {"train.config.use_sde", "continuous-action", "CartPole-v1"});
  v1::JobSpec bad_freq = TrainSpec(1, 0, "Pendulum-v1");
  bad_freq.mutable_train()->mutable_config()->set_sde_sample_freq(0);
  ExpectRefused(Refusal(bad_freq), absl::StatusCode::kInvalidArgument,
                {"train.config.sde_sample_freq = 0", "-1 or 1..1000000"});
  v1::JobSpec bad_std = TrainSpec(1, 0, "MountainCarContinuous-v0");
  bad_std.mutable_train()->mutable_config()->set_log_std_init(5.0);
  ExpectRefused(Refusal(bad_std), absl::StatusCode::kInvalidArgument,
                {"train.config.log_std_init = 5", "[-20, 2]"});
}

// A Pendulum-v1 chain on tiny budgets: a Gaussian teacher of 128 steps, 300 collected rows,
// a depth-2 regression tree, a ridge student, a 2-round DAgger tree, evaluations of 2 episodes.
struct ContinuousChain {
  JobRecord train, collect, tree, linear, dagger, eval_tree, eval_teacher;
};

class ContinuousJobsTest : public JobKindsTest {
 protected:
  ContinuousChain RunChain() {
    ContinuousChain c;
    v1::JobSpec train = TrainSpec(7, 128, "Pendulum-v1");
    v1::PpoOverrides* config = train.mutable_train()->mutable_config();
    config->set_num_envs(2);
    config->set_n_steps(64);
    config->set_n_epochs(2);
    c.train = Run(train);
    c.collect = Run(Collect(c.train.id, 300));
    v1::JobSpec tree = Distill(c.collect.id, v1::STUDENT_TREE);
    tree.mutable_distill()->mutable_tree()->set_max_depth(2);
    c.tree = Run(tree);
    v1::JobSpec linear = Distill(c.collect.id, v1::STUDENT_LINEAR);
    linear.mutable_distill()->mutable_linear()->set_alpha(0.5);
    c.linear = Run(linear);
    v1::JobSpec dagger = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
    dagger.mutable_distill()->mutable_tree()->set_max_depth(2);
    dagger.mutable_distill()->mutable_dagger()->set_iterations(2);
    dagger.mutable_distill()->mutable_dagger()->set_steps_per_iteration(100);
    dagger.mutable_distill()->mutable_dagger()->set_eval_episodes(1);
    c.dagger = Run(dagger);
    c.eval_tree = Run(Evaluate(c.tree.id, 2));
    c.eval_teacher = Run(Evaluate(c.train.id, 2));
    return c;
  }
};

TEST_F(ContinuousJobsTest, TrainCollectDistillEvaluate) {
  const ContinuousChain c = RunChain();
  const v1::TrainResult& train = c.train.result.train();
  EXPECT_EQ(train.env_id(), "Pendulum-v1");
  EXPECT_EQ(train.timesteps(), 128);
  EXPECT_EQ(train.curve_size(), 1);  // one rollout of 2 x 64 steps

  const v1::DatasetResult& data = c.collect.result.collect();
  EXPECT_EQ(data.rows(), 300);
  EXPECT_EQ(data.episodes(), 2);  // Pendulum-v1 episodes are 200 steps
  EXPECT_EQ(data.class_counts_size(), 0);

  const v1::DistillResult& tree = c.tree.result.distill();
  ASSERT_TRUE(tree.has_tree());
  EXPECT_EQ(tree.tree().criterion(), "squared_error");
  EXPECT_LE(tree.tree().n_leaves(), 4);
  EXPECT_EQ(tree.tree().nodes(0).feature_name().empty(), tree.tree().n_leaves() == 1);
  EXPECT_EQ(tree.tree().nodes(0).value_size(), 1);  // one action component
  EXPECT_EQ(tree.tree().nodes(0).action_name(), "Torque");
  EXPECT_EQ(tree.train_accuracy(), 0.0);
  ASSERT_TRUE(tree.has_train_mae() && tree.has_train_r_squared());
  EXPECT_GE(tree.train_mae(), 0.0);
  EXPECT_LE(tree.train_mae(), 4.0);  // torques lie in [-2, 2]
  EXPECT_LE(tree.train_r_squared(), 1.0);
  EXPECT_EQ(tree.feature_importances_size(), 3);
  EXPECT_EQ(tree.feature_std_size(), 3);
  EXPECT_EQ(c.tree.spec.distill().tree().criterion(), "squared_error");

  const v1::DistillResult& linear = c.linear.result.distill();
  ASSERT_TRUE(linear.has_linear());
  ASSERT_EQ(linear.linear().rows_size(), 1);
  EXPECT_EQ(linear.linear().rows(0).weights_size(), 3);
  EXPECT_EQ(linear.linear().rows(0).action_name(), "Torque");
  EXPECT_EQ(linear.linear().alpha(), 0.5);
  EXPECT_EQ(linear.linear().feature_names(2), "Angular velocity");

  const v1::DistillResult& dagger = c.dagger.result.distill();
  ASSERT_EQ(dagger.rounds_size(), 2);
  EXPECT_EQ(dagger.rounds(0).rows(), 100);
  EXPECT_EQ(dagger.rounds(1).rows(), 200);
  EXPECT_TRUE(dagger.rounds(1).has_train_r_squared());
  EXPECT_EQ(dagger.aggregated_rows(), 200);

  const v1::EvaluateResult& eval_tree = c.eval_tree.result.evaluate();
  EXPECT_EQ(eval_tree.episodes(), 2);
  EXPECT_EQ(eval_tree.lengths(0), 200);
  EXPECT_LE(eval_tree.max_return(), 0.0);  // Pendulum-v1 rewards are never positive
  EXPECT_FALSE(eval_tree.solved());        // no threshold
  EXPECT_FALSE(eval_tree.has_fidelity());
  ASSERT_TRUE(eval_tree.has_action_mae() && eval_tree.has_action_r_squared());
  EXPECT_GE(eval_tree.action_mae(), 0.0);
  EXPECT_LE(eval_tree.action_mae(), 4.0);
  EXPECT_EQ(c.eval_tree.spec.evaluate().teacher(), c.train.id);
  const v1::EvaluateResult& eval_teacher = c.eval_teacher.result.evaluate();
  EXPECT_FALSE(eval_teacher.has_action_mae());
  EXPECT_EQ(eval_teacher.lengths(1), 200);

  // Rules and explanations of the students (the handlers called directly; auth is disabled).
  TokenAuth auth;
  ArtifactServiceImpl service(&manager(), artifacts_.get(), &auth);
  v1::GetRulesRequest rules;
  rules.set_id(c.tree.id);
  rules.set_format("text");
  v1::GetRulesResponse text;
  ASSERT_TRUE(service.GetRules(nullptr, &rules, &text).ok());
  EXPECT_THAT(text.content(), HasSubstr("Torque = "));
  rules.set_format("dot");
  v1::GetRulesResponse dot;
  ASSERT_TRUE(service.GetRules(nullptr, &rules, &dot).ok());
  EXPECT_THAT(dot.content(), HasSubstr("digraph"));
  rules.set_format("onnx");
  v1::GetRulesResponse onnx;
  EXPECT_EQ(service.GetRules(nullptr, &rules, &onnx).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  rules.set_id(c.linear.id);
  rules.set_format("json");
  EXPECT_EQ(service.GetRules(nullptr, &rules, &onnx).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);

  v1::ExplainRequest explain;
  explain.set_id(c.tree.id);
  for (float v : {0.5f, -0.5f, 1.0f}) explain.add_observation(v);
  v1::ExplainResponse why;
  ASSERT_TRUE(service.Explain(nullptr, &explain, &why).ok());
  const v1::Explanation& e = why.explanation();
  ASSERT_EQ(e.action_values_size(), 1);
  EXPECT_GE(e.action_values(0), -2.0);
  EXPECT_LE(e.action_values(0), 2.0);
  EXPECT_THAT(e.action_name(), HasSubstr("Torque = "));
  ASSERT_TRUE(e.has_tree());
  EXPECT_EQ(e.tree().path_size(), tree.tree().depth());
  ASSERT_EQ(e.tree().leaf_value_size(), 1);
  // Inside the box the action is the leaf's mean, rounded to float32.
  if (std::abs(e.tree().leaf_value(0)) <= 2.0) {
    EXPECT_EQ(e.action_values(0), static_cast<float>(e.tree().leaf_value(0)));
  }
  explain.set_id(c.linear.id);
  ASSERT_TRUE(service.Explain(nullptr, &explain, &why).ok());
  ASSERT_TRUE(why.explanation().has_linear());
  const v1::ClassContribution& torque = why.explanation().linear().contributions(0);
  double sum = torque.intercept();
  for (const v1::FeatureContribution& f : torque.features()) sum += f.contribution();
  EXPECT_NEAR(sum, torque.logit(), 1e-12);
  explain.add_observation(0.0f);  // 4 values for a 3-feature environment
  EXPECT_EQ(service.Explain(nullptr, &explain, &why).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

// VIPER for continuous actions: the Gaussian teacher's critic weights the states; the job
// runs its rounds and records the method.
TEST_F(ContinuousJobsTest, ViperDistillsWithTheGaussianTeachersCritic) {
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

TEST_F(ContinuousJobsTest, StudentChoicesThatDoNotFitAreRefused) {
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

TEST_F(ContinuousJobsTest, TheSameSeedGivesTheSameBits) {
  const ContinuousChain a = RunChain();
  const ContinuousChain b = RunChain();
  EXPECT_EQ(*artifacts_->ReadBytes(a.train.id), *artifacts_->ReadBytes(b.train.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.collect.id), *artifacts_->ReadBytes(b.collect.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.dagger.id), *artifacts_->ReadBytes(b.dagger.id));
  EXPECT_TRUE(SameResult(a.eval_tree.result, b.eval_tree.result));
}

}  // namespace
}  // namespace xrl::server
