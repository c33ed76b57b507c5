// Replays every trajectory and transition that Gymnasium 1.3.0 recorded (numpy 1.24; the
// continuous environments per golden/SPEC-continuous.md) (tests/testdata/golden,
// copied from the project's shared golden set) and requires bit-exact agreement: == on state,
// observation, reward and flags.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "tests/env_param_name.h"
#include "tests/testdata_path.h"

namespace xrl::envs {
namespace {

std::vector<nlohmann::json> ReadJsonLines(const std::string& name) {
  std::ifstream in(xrl::testing::TestDataPath("golden/" + name));
  EXPECT_TRUE(in.good()) << name;
  std::vector<nlohmann::json> records;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) records.push_back(nlohmann::json::parse(line));
  }
  return records;
}

std::vector<float> AsFloats(const nlohmann::json& values) {
  std::vector<float> out;
  // Golden observations are float32 values written as their exact double value.
  for (const auto& v : values) out.push_back(static_cast<float>(v.get<double>()));
  return out;
}

std::unique_ptr<Env> Make(const std::string& id) {
  absl::StatusOr<std::unique_ptr<Env>> env = MakeEnv(id);
  EXPECT_TRUE(env.ok()) << env.status();
  return *std::move(env);
}

// One step with a recorded action: an integer for discrete environments, a list of float32
// values (written as their exact doubles) for continuous ones.
StepResult StepRecorded(Env& env, const nlohmann::json& action, std::span<float> obs) {
  if (!env.continuous_actions()) return env.Step(action.get<int>(), obs);
  const std::vector<float> a = AsFloats(action);
  EXPECT_TRUE(env.ValidateAction(a).ok());
  return env.Step(a, obs);
}

// Steps `env` through the episode's recorded actions, checking every field of every step.
// Returns the number of steps that matched completely.
int ReplaySteps(Env& env, const nlohmann::json& episode) {
  std::vector<float> obs(env.obs_dim());
  int matched = 0;
  for (const nlohmann::json& step : episode["steps"]) {
    const StepResult r = StepRecorded(env, step["a"], obs);
    const bool ok = env.GetState() == step["s_next"].get<std::vector<double>>() &&
                    obs == AsFloats(step["obs"]) && r.reward == step["r"].get<double>() &&
                    r.terminated == step["term"].get<bool>() &&
                    r.truncated == step["trunc"].get<bool>();
    if (!ok) {
      ADD_FAILURE() << episode["env_id"] << " episode " << episode["episode"]
                    << " diverges at step " << matched;
      break;
    }
    ++matched;
  }
  return matched;
}

class GoldenEpisodeTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenEpisodeTest, SeededResetGivesGymnasiumInitialState) {
  const std::vector<nlohmann::json> episodes = ReadJsonLines(GetParam() + ".jsonl");
  ASSERT_FALSE(episodes.empty());
  std::unique_ptr<Env> env = Make(GetParam());
  std::vector<float> obs(env->obs_dim());
  for (const nlohmann::json& ep : episodes) {
    env->Reset(ep["reset_seed"].get<uint64_t>(), obs);
    EXPECT_EQ(env->GetState(), ep["initial_state"].get<std::vector<double>>())
        << "episode " << ep["episode"];
    EXPECT_EQ(obs, AsFloats(ep["reset_obs"])) << "episode " << ep["episode"];
  }
}

TEST_P(GoldenEpisodeTest, SeededEpisodesReplayExactly) {
  int total_steps = 0;
  for (const nlohmann::json& ep : ReadJsonLines(GetParam() + ".jsonl")) {
    std::unique_ptr<Env> env = Make(GetParam());
    std::vector<float> obs(env->obs_dim());
    env->Reset(ep["reset_seed"].get<uint64_t>(), obs);
    const int matched = ReplaySteps(*env, ep);
    EXPECT_EQ(matched, ep["length"].get<int>());
    total_steps += matched;
  }
  EXPECT_GT(total_steps, 0);
}

TEST_P(GoldenEpisodeTest, EpisodesFromSetStateReplayExactly) {
  for (const nlohmann::json& ep : ReadJsonLines(GetParam() + ".jsonl")) {
    std::unique_ptr<Env> env = Make(GetParam());
    std::vector<float> obs(env->obs_dim());
    ASSERT_TRUE(env->SetState(ep["initial_state"].get<std::vector<double>>(), obs).ok());
    EXPECT_EQ(ReplaySteps(*env, ep), ep["length"].get<int>());
  }
}

TEST_P(GoldenEpisodeTest, TransitionsMatchExactly) {
  const std::vector<nlohmann::json> transitions = ReadJsonLines(GetParam() + ".transitions.jsonl");
  ASSERT_GE(transitions.size(), 1000u);
  std::unique_ptr<Env> env = Make(GetParam());
  env->set_max_episode_steps(0);  // single steps of the unwrapped environment
  std::vector<float> obs(env->obs_dim());
  int mismatches = 0;
  int refused = 0;
  for (const nlohmann::json& t : transitions) {
    const bool already = t.value("already_terminated", false);
    const std::vector<double> s = t["s"].get<std::vector<double>>();
    // Issue 25 item 2: a few recorded states lie outside the ranges SetState accepts (Acrobot's
    // velocities beyond Gymnasium's own clamps); those are refused, naming the component.
    bool in_range = true;
    for (size_t i = 0; i < s.size(); ++i) {
      in_range = in_range && s[i] >= env->spec().state_low[i] && s[i] <= env->spec().state_high[i];
    }
    if (!in_range) {
      const absl::Status refusal = env->SetState(s, obs, already);
      EXPECT_EQ(refusal.code(), absl::StatusCode::kInvalidArgument) << t["tag"];
      EXPECT_NE(refusal.message().find("is out of range"), std::string::npos) << refusal;
      ++refused;
      continue;
    }
    ASSERT_TRUE(env->SetState(s, obs, already).ok()) << t["tag"];
    const StepResult r = StepRecorded(*env, t["a"], obs);
    const bool ok = env->GetState() == t["s_next"].get<std::vector<double>>() &&
                    obs == AsFloats(t["obs"]) && r.reward == t["r"].get<double>() &&
                    r.terminated == t["term"].get<bool>() && !r.truncated;
    if (!ok) {
      ++mismatches;
      ADD_FAILURE() << "transition " << t["tag"] << " from " << t["s"] << " action " << t["a"];
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Only Acrobot bounds a component more tightly than the numeric +-1e6 (44 of its 1021 recorded
  // transitions start beyond its velocity clamps); every other transition replays.
  EXPECT_EQ(refused, GetParam() == "Acrobot-v1" ? 44 : 0);
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, GoldenEpisodeTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0", "Acrobot-v1",
                                           "Pendulum-v1", "MountainCarContinuous-v0"),
                         xrl::testing::EnvParamName);

}  // namespace
}  // namespace xrl::envs
