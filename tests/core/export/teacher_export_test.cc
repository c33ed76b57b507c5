#include "core/export/teacher_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "core/envs/registry.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_policy.h"
#include "core/random/pcg64.h"

namespace xrl::exports {
namespace {

// A PPO teacher with orthogonal weights (output gain 1, so logits are not all near 0) and, when
// asked, a normaliser fitted to a spread-out batch.
rl::PpoTeacher MakeTeacher(const std::string& env_id, nn::Activation activation, bool normalise,
                           uint64_t seed) {
  const envs::EnvSpec& env = **envs::FindEnv(env_id);
  rl::PpoConfig config;
  config.env_id = env_id;
  random::Pcg64 rng(seed);
  nn::Mlp actor(env.obs_dim(), {64, 64}, env.num_actions(), activation);
  actor.InitOrthogonal(rng, std::sqrt(2.0), 1.0);
  nn::Mlp critic(env.obs_dim(), {64, 64}, 1, activation);
  critic.InitOrthogonal(rng, std::sqrt(2.0), 1.0);
  std::optional<rl::ObservationNormalizer> norm;
  if (normalise) {
    norm.emplace(env.obs_dim(), 5.0);
    std::vector<float> batch(static_cast<size_t>(env.obs_dim()) * 500);
    for (size_t i = 0; i < batch.size(); ++i) {
      batch[i] =
          static_cast<float>(3.0 * rng.NextDouble() - 1.0 + 0.5 * static_cast<double>(i % 3));
    }
    norm->Update(batch, 500);
  }
  return rl::PpoTeacher(config, std::move(actor), std::move(critic), std::move(norm));
}

class TeacherRoundTripTest
    : public ::testing::TestWithParam<std::tuple<std::string, nn::Activation, bool>> {};

TEST_P(TeacherRoundTripTest, ImportedExportActsAsXrlOnTenThousandObservations) {
  const auto& [env_id, activation, normalise] = GetParam();
  const rl::PpoTeacher teacher = MakeTeacher(env_id, activation, normalise, 42);
  absl::StatusOr<std::string> bytes = TeacherToOnnx(teacher);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const envs::EnvSpec& env = **envs::FindEnv(env_id);
  absl::StatusOr<OnnxPolicy> imported = OnnxPolicy::FromBytes(*bytes, env, {});
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->output(), "logits");
  EXPECT_EQ(imported->output_kind(), OnnxOutputKind::kLogits);

  random::Pcg64 rng(9);
  int differ = 0, near_ties = 0;
  std::vector<int> counts(static_cast<size_t>(env.num_actions()), 0);
  for (int k = 0; k < 10000; ++k) {
    std::vector<float> x(static_cast<size_t>(env.obs_dim()));
    for (float& v : x) v = static_cast<float>(4.0 * rng.NextDouble() - 2.0);
    const int want = teacher.Act(x);
    ++counts[static_cast<size_t>(want)];
    const std::vector<float> logits = imported->Evaluate(x);
    std::vector<float> sorted = logits;
    std::sort(sorted.begin(), sorted.end());
    const bool tie = sorted.back() - sorted[sorted.size() - 2] <=
                     1e-5f * std::max(1.0f, std::abs(sorted.back()));
    near_ties += tie;
    if (imported->Act(x) != want) {
      ++differ;
      EXPECT_TRUE(tie) << "observation " << k << " differs without a near-tie";
    }
    std::vector<double> p(static_cast<size_t>(env.num_actions())), q(p.size());
    teacher.ActionProbabilities(x, p);
    imported->ActionProbabilities(x, q);
    for (size_t a = 0; a < p.size(); ++a) EXPECT_NEAR(p[a], q[a], 1e-4);
  }
  EXPECT_LE(differ, 5) << near_ties << " near-ties";
  // Every action is taken: the comparison means something.
  for (int n : counts) EXPECT_GT(n, 100);
}

INSTANTIATE_TEST_SUITE_P(
    Envs, TeacherRoundTripTest,
    ::testing::Values(std::make_tuple("CartPole-v1", nn::Activation::kTanh, true),
                      std::make_tuple("MountainCar-v0", nn::Activation::kTanh, true),
                      std::make_tuple("Acrobot-v1", nn::Activation::kRelu, false)));

TEST(TeacherExportTest, SameTeacherSameBytesAndMetadata) {
  const rl::PpoTeacher teacher = MakeTeacher("CartPole-v1", nn::Activation::kTanh, true, 1);
  absl::StatusOr<std::string> a = TeacherToOnnx(teacher);
  absl::StatusOr<std::string> b = TeacherToOnnx(teacher);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  onnx::ModelProto model;
  ASSERT_TRUE(model.ParseFromString(*a));
  std::vector<std::string> ops;
  for (const onnx::NodeProto& n : model.graph().node()) ops.push_back(n.op_type());
  EXPECT_THAT(ops,
              ::testing::ElementsAre("Sub", "Div", "Clip", "Gemm", "Tanh", "Gemm", "Tanh", "Gemm"));
  bool env_found = false;
  for (const auto& p : model.metadata_props())
    env_found |= p.key() == "env_id" && p.value() == "CartPole-v1";
  EXPECT_TRUE(env_found);
}

// A Gaussian PPO teacher whose mean spreads over and beyond the action box (output gain 10), so
// the export's Clip is exercised on both sides; with a normaliser when asked.
rl::GaussianPpoTeacher MakeGaussianTeacher(const std::string& env_id, bool normalise,
                                           uint64_t seed) {
  const envs::EnvSpec& env = **envs::FindEnv(env_id);
  rl::GaussianPpoConfig config = *rl::GaussianPpoPreset(env_id);
  config.use_sde = false;
  config.ppo.normalize_obs = normalise;
  random::Pcg64 rng(seed);
  nn::Mlp actor(env.obs_dim(), {64, 64}, env.action_dim(), nn::Activation::kTanh);
  actor.InitOrthogonal(rng, std::sqrt(2.0), 10.0);
  nn::Mlp critic(env.obs_dim(), {64, 64}, 1, nn::Activation::kTanh);
  critic.InitOrthogonal(rng, std::sqrt(2.0), 1.0);
  std::optional<rl::ObservationNormalizer> norm;
  if (normalise) {
    norm.emplace(env.obs_dim(), 5.0);
    std::vector<float> batch(static_cast<size_t>(env.obs_dim()) * 500);
    for (size_t i = 0; i < batch.size(); ++i) {
      batch[i] =
          static_cast<float>(2.0 * rng.NextDouble() - 0.5 + 0.3 * static_cast<double>(i % 3));
    }
    norm->Update(batch, 500);
  }
  Eigen::VectorXf log_std = Eigen::VectorXf::Constant(env.action_dim(), -0.5f);
  return rl::GaussianPpoTeacher(config, std::move(actor), std::move(critic), std::move(log_std),
                                std::move(norm));
}

class GaussianTeacherRoundTripTest
    : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(GaussianTeacherRoundTripTest, ImportedExportActsAsXrlOnTenThousandObservations) {
  const auto& [env_id, normalise] = GetParam();
  const rl::GaussianPpoTeacher teacher = MakeGaussianTeacher(env_id, normalise, 7);
  absl::StatusOr<std::string> bytes = TeacherToOnnx(teacher);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const envs::EnvSpec& env = **envs::FindEnv(env_id);
  absl::StatusOr<OnnxContinuousPolicy> imported = OnnxContinuousPolicy::FromBytes(*bytes, env, {});
  ASSERT_TRUE(imported.ok()) << imported.status();
  EXPECT_EQ(imported->output(), "action");

  random::Pcg64 rng(11);
  const float low = env.action_box.low[0], high = env.action_box.high[0];
  int clipped = 0, inside = 0;
  double worst = 0.0;  // largest relative difference seen
  for (int k = 0; k < 10000; ++k) {
    std::vector<float> x(static_cast<size_t>(env.obs_dim()));
    for (float& v : x) v = static_cast<float>(4.0 * rng.NextDouble() - 2.0);
    std::vector<float> want(static_cast<size_t>(env.action_dim()));
    teacher.Act(x, want);
    // The graph's own output (before the importer's clipping) is already clipped.
    const std::vector<float> got = imported->Evaluate(x);
    ASSERT_EQ(got.size(), want.size());
    for (size_t a = 0; a < want.size(); ++a) {
      EXPECT_GE(got[a], low);
      EXPECT_LE(got[a], high);
      const double diff = std::abs(static_cast<double>(got[a]) - want[a]) /
                          std::max(1.0, std::abs(static_cast<double>(want[a])));
      worst = std::max(worst, diff);
      EXPECT_LE(diff, 1e-5) << "observation " << k;
      (want[a] == low || want[a] == high ? clipped : inside) += 1;
    }
  }
  // Both sides of the Clip are exercised: the comparison means something.
  EXPECT_GT(clipped, 100) << "worst relative difference " << worst;
  EXPECT_GT(inside, 100) << "worst relative difference " << worst;
}

INSTANTIATE_TEST_SUITE_P(Envs, GaussianTeacherRoundTripTest,
                         ::testing::Values(std::make_tuple("Pendulum-v1", false),
                                           std::make_tuple("MountainCarContinuous-v0", true)));

TEST(TeacherExportTest, AGaussianTeacherEndsInAClipToTheActionBox) {
  const rl::GaussianPpoTeacher teacher = MakeGaussianTeacher("Pendulum-v1", false, 3);
  absl::StatusOr<std::string> bytes = TeacherToOnnx(teacher);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  onnx::ModelProto model;
  ASSERT_TRUE(model.ParseFromString(*bytes));
  std::vector<std::string> ops;
  for (const onnx::NodeProto& n : model.graph().node()) ops.push_back(n.op_type());
  EXPECT_THAT(ops, ::testing::ElementsAre("Gemm", "Tanh", "Gemm", "Tanh", "Gemm", "Clip"));
  ASSERT_EQ(model.graph().output_size(), 1);
  EXPECT_EQ(model.graph().output(0).name(), "action");
  bool tagged = false;
  for (const auto& p : model.metadata_props())
    tagged |= p.key() == "xrl_teacher" && p.value() == "gaussian_ppo";
  EXPECT_TRUE(tagged);
}

}  // namespace
}  // namespace xrl::exports
