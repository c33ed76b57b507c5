// Properties every environment must have (envpool's triad plus cloning and the time limit).
#include "core/envs/env.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/envs/acrobot.h"
#include "core/envs/pendulum.h"
#include "core/envs/registry.h"
#include "core/random/pcg64.h"
#include "tests/env_param_name.h"

namespace xrl::envs {
namespace {

struct Trace {
  std::vector<std::vector<double>> states;
  std::vector<double> rewards;
  bool operator==(const Trace&) const = default;
};

// Steps `env` with a random action from `actions`: a uniform action id for discrete environments,
// a float32 uniform over 1.5 times the action box for continuous ones (out-of-box values are
// legal, the dynamics clip them).
StepResult StepRandom(Env& env, random::Pcg64& actions, std::span<float> obs) {
  if (!env.continuous_actions()) {
    return env.Step(static_cast<int>(actions.NextUint64() % env.num_actions()), obs);
  }
  std::vector<float> a(env.action_dim());
  for (int i = 0; i < env.action_dim(); ++i) {
    const double half = 0.75 * (env.spec().action_box.high[i] - env.spec().action_box.low[i]);
    const double mid = 0.5 * (env.spec().action_box.high[i] + env.spec().action_box.low[i]);
    a[i] = static_cast<float>(actions.Uniform(mid - half, mid + half));
  }
  return env.Step(a, obs);
}

// Steps with a fixed action: id k for discrete environments; for continuous ones k = 0 is the
// box's low corner and k = 1 its high corner.
StepResult StepFixed(Env& env, int k, std::span<float> obs) {
  if (!env.continuous_actions()) return env.Step(k, obs);
  const std::vector<float>& corner =
      k == 0 ? env.spec().action_box.low : env.spec().action_box.high;
  return env.Step(corner, obs);
}

// Runs `steps` random actions (from `action_seed`), resetting after each episode without a seed.
Trace RunRandom(Env& env, uint64_t seed, uint64_t action_seed, int steps) {
  random::Pcg64 actions(action_seed);
  std::vector<float> obs(env.obs_dim());
  Trace trace;
  env.Reset(seed, obs);
  for (int t = 0; t < steps; ++t) {
    const StepResult r = StepRandom(env, actions, obs);
    trace.states.push_back(env.GetState());
    trace.rewards.push_back(r.reward);
    if (r.terminated || r.truncated) env.Reset(std::nullopt, obs);
  }
  return trace;
}

// Runs `fn` on a thread of its own and waits up to `limit`: false if it has not returned by then
// (the thread is left running, detached, so that a step that never ends fails the test instead of
// hanging it). `fn` must own everything it touches.
bool FinishesWithin(std::chrono::milliseconds limit, std::function<void()> fn) {
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> finished = done->get_future();
  std::thread([done, fn = std::move(fn)] {
    fn();
    done->set_value();
  }).detach();
  return finished.wait_for(limit) == std::future_status::ready;
}

// Every action worth trying from one state: each discrete action; for continuous environments the
// box's corners, zero and a far out-of-box value (clipped by the dynamics).
std::vector<std::vector<float>> ContinuousProbeActions(const Env& env) {
  return {env.spec().action_box.low, env.spec().action_box.high,
          std::vector<float>(env.action_dim(), 0.f), std::vector<float>(env.action_dim(), 1e30f)};
}

class EnvPropertyTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Env> Make() {
    absl::StatusOr<std::unique_ptr<Env>> env = MakeEnv(GetParam());
    EXPECT_TRUE(env.ok());
    return *std::move(env);
  }
};

TEST_P(EnvPropertyTest, SameSeedGivesSameTrajectory) {
  auto a = Make();
  auto b = Make();
  EXPECT_EQ(RunRandom(*a, 5, 9, 2000), RunRandom(*b, 5, 9, 2000));
}

TEST_P(EnvPropertyTest, DifferentSeedsDiffer) {
  auto a = Make();
  auto b = Make();
  std::vector<float> obs_a(a->obs_dim()), obs_b(b->obs_dim());
  a->Reset(1, obs_a);
  b->Reset(2, obs_b);
  EXPECT_NE(a->GetState(), b->GetState());
  EXPECT_NE(RunRandom(*a, 1, 9, 300), RunRandom(*b, 2, 9, 300));
}

TEST_P(EnvPropertyTest, ObservationsStayWithinBounds) {
  auto env = Make();
  random::Pcg64 actions(11);
  std::vector<float> obs(env->obs_dim());
  env->Reset(3, obs);
  ASSERT_TRUE(env->spec().observation_space.Contains(obs));
  for (int t = 0; t < 5000; ++t) {
    const StepResult r = StepRandom(*env, actions, obs);
    ASSERT_TRUE(env->spec().observation_space.Contains(obs)) << "step " << t;
    if (r.terminated || r.truncated) {
      env->Reset(std::nullopt, obs);
      ASSERT_TRUE(env->spec().observation_space.Contains(obs));
    }
  }
}

TEST_P(EnvPropertyTest, UnseededResetContinuesTheGenerator) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(42, obs);
  const std::vector<double> first = env->GetState();
  env->Reset(std::nullopt, obs);
  EXPECT_NE(env->GetState(), first);
  env->Reset(42, obs);
  EXPECT_EQ(env->GetState(), first);
}

TEST_P(EnvPropertyTest, TimeLimitTruncatesAtMaxEpisodeSteps) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  const int limit = env->spec().max_episode_steps;
  ASSERT_GT(limit, 0);
  // From a fixed state, ignore termination (the environments keep stepping) and count.
  env->Reset(0, obs);
  StepResult r;
  for (int t = 1; t <= limit; ++t) {
    r = StepFixed(*env, 0, obs);
    ASSERT_EQ(r.truncated, t == limit) << "step " << t;
  }
  EXPECT_EQ(env->elapsed_steps(), limit);
  env->set_max_episode_steps(0);
  EXPECT_FALSE(StepFixed(*env, 0, obs).truncated);
}

TEST_P(EnvPropertyTest, CloneIsIndependentAndIdentical) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(17, obs);
  StepFixed(*env, 1, obs);
  std::unique_ptr<Env> copy = env->Clone();
  EXPECT_EQ(copy->GetState(), env->GetState());
  EXPECT_EQ(copy->elapsed_steps(), env->elapsed_steps());
  std::vector<float> obs_copy(copy->obs_dim());
  const std::vector<double> before = env->GetState();
  StepFixed(*copy, 0, obs_copy);
  EXPECT_EQ(env->GetState(), before);
  StepFixed(*env, 0, obs);
  EXPECT_EQ(env->GetState(), copy->GetState());
  // The generator is copied too: the next unseeded resets agree.
  env->Reset(std::nullopt, obs);
  copy->Reset(std::nullopt, obs_copy);
  EXPECT_EQ(env->GetState(), copy->GetState());
}

TEST_P(EnvPropertyTest, SetStateRejectsWrongLengthAndNonFinite) {
  auto env = Make();
  std::vector<float> obs(env->obs_dim());
  env->Reset(0, obs);
  const std::vector<double> kept = env->GetState();
  std::vector<double> too_long(env->state_dim() + 1, 0.0);
  absl::Status s = env->SetState(too_long, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("needs"), std::string::npos) << s;
  std::vector<double> nan_state(env->state_dim(), 0.0);
  nan_state.back() = std::nan("");
  s = env->SetState(nan_state, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(env->spec().state_names.back()), std::string::npos) << s;
  // Issue 15: 1e308 gave an infinite observation, and a step from it NaN states.
  std::vector<double> huge(env->state_dim(), 0.0);
  huge.front() = 1e308;
  s = env->SetState(huge, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("is out of range for " + env->spec().id), std::string::npos) << s;
  huge.front() = -1e6;
  EXPECT_TRUE(env->SetState(huge, obs).ok());
  EXPECT_TRUE(env->SetState(kept, obs).ok());
  EXPECT_EQ(env->GetState(), kept);  // a rejected state changes nothing
}

// Issue 25 item 2: every component states its range; SetState accepts both ends and refuses the
// next double beyond either, naming the component and the range.
TEST_P(EnvPropertyTest, SetStateEnforcesEveryComponentsStatedRange) {
  auto env = Make();
  const EnvSpec& spec = env->spec();
  ASSERT_EQ(static_cast<int>(spec.state_low.size()), env->state_dim());
  ASSERT_EQ(static_cast<int>(spec.state_high.size()), env->state_dim());
  std::vector<float> obs(env->obs_dim());
  for (int i = 0; i < env->state_dim(); ++i) {
    ASSERT_LT(spec.state_low[i], 0.0) << i;  // zero is inside: the other components stay there
    ASSERT_GT(spec.state_high[i], 0.0) << i;
    std::vector<double> state(env->state_dim(), 0.0);
    for (double edge : {spec.state_low[i], spec.state_high[i]}) {
      state[i] = edge;
      EXPECT_TRUE(env->SetState(state, obs).ok()) << spec.state_names[i] << " = " << edge;
    }
    for (double beyond :
         {std::nextafter(spec.state_low[i], -1e308), std::nextafter(spec.state_high[i], 1e308)}) {
      state[i] = beyond;
      const absl::Status s = env->SetState(state, obs);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << spec.state_names[i];
      EXPECT_NE(s.message().find("(" + spec.state_names[i] + ")"), std::string::npos) << s;
      EXPECT_NE(s.message().find("allowed "), std::string::npos) << s;
    }
  }
}

// Issue 25 item 2: one step from any state SetState accepts finishes promptly and stays finite:
// random states across the whole ranges and near zero, every corner of the ranges, each with
// every action (continuous: the box's corners, zero and 1e30).
TEST_P(EnvPropertyTest, OneStepFromAnyValidStateFinishesPromptly) {
  auto env = Make();
  const EnvSpec& spec = env->spec();
  const int dim = env->state_dim();
  std::vector<std::vector<double>> states;
  random::Pcg64 rng(2025);
  for (int k = 0; k < 300; ++k) {
    std::vector<double> s(dim);
    for (int i = 0; i < dim; ++i) {
      const double scale = k % 3 == 0 ? 1.0 : (k % 3 == 1 ? 1e-3 : 1e-6);  // wide and near zero
      s[i] = rng.Uniform(spec.state_low[i] * scale, spec.state_high[i] * scale);
    }
    states.push_back(s);
  }
  for (int mask = 0; mask < (1 << dim); ++mask) {
    std::vector<double> s(dim);
    for (int i = 0; i < dim; ++i) s[i] = (mask >> i) & 1 ? spec.state_high[i] : spec.state_low[i];
    states.push_back(s);
  }
  std::shared_ptr<Env> shared = std::move(env);
  auto steps_and_finite = std::make_shared<bool>(false);
  const bool finished =
      FinishesWithin(std::chrono::seconds(20), [shared, states, steps_and_finite] {
        Env& e = *shared;
        std::vector<float> obs(e.obs_dim());
        bool all_finite = true;
        for (const std::vector<double>& s : states) {
          const int n = e.continuous_actions() ? 4 : e.num_actions();
          for (int a = 0; a < n; ++a) {
            if (!e.SetState(s, obs).ok())
              return;  // a valid state refused: steps_and_finite stays false
            const StepResult r =
                e.continuous_actions() ? e.Step(ContinuousProbeActions(e)[a], obs) : e.Step(a, obs);
            all_finite = all_finite && std::isfinite(r.reward);
            for (double v : e.GetState()) all_finite = all_finite && std::isfinite(v);
            for (float v : obs) all_finite = all_finite && std::isfinite(v);
          }
        }
        *steps_and_finite = all_finite;
      });
  ASSERT_TRUE(finished) << spec.id << ": a step from a valid state did not finish within 20 s";
  EXPECT_TRUE(*steps_and_finite) << spec.id
                                 << ": a valid state was refused or a step gave non-finite values";
}

TEST_P(EnvPropertyTest, ValidateActionNamesTheRange) {
  auto env = Make();
  if (env->continuous_actions()) {
    const absl::Status id = env->ValidateAction(0);
    EXPECT_EQ(id.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(id.message().find("continuous"), std::string::npos) << id;
    EXPECT_TRUE(env->ValidateAction(env->spec().action_box.high).ok());
    const std::vector<float> far = {1e30f};  // outside the box: Gymnasium accepts and clips it
    EXPECT_TRUE(env->ValidateAction(far).ok());
    const std::vector<float> nan = {std::nanf("")};
    const absl::Status n = env->ValidateAction(nan);
    EXPECT_EQ(n.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(n.message().find(env->spec().action_names[0]), std::string::npos) << n;
    const std::vector<float> two = {0.f, 0.f};
    const absl::Status w = env->ValidateAction(two);
    EXPECT_EQ(w.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(w.message().find("needs 1"), std::string::npos) << w;
    return;
  }
  const std::vector<float> floats = {0.f};
  EXPECT_EQ(env->ValidateAction(floats).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(env->ValidateAction(0).ok());
  EXPECT_TRUE(env->ValidateAction(env->num_actions() - 1).ok());
  const absl::Status s = env->ValidateAction(env->num_actions());
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("0.." + std::to_string(env->num_actions() - 1)), std::string::npos);
  EXPECT_FALSE(env->ValidateAction(-1).ok());
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, EnvPropertyTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0", "Acrobot-v1",
                                           "Pendulum-v1", "MountainCarContinuous-v0"),
                         xrl::testing::EnvParamName);

// Gymnasium's CartPole pays 0.0 for out-of-bounds steps after termination until reset.
TEST(CartPoleTest, RewardIsZeroAfterTerminationUntilReset) {
  auto env = *MakeEnv("CartPole-v1");
  std::vector<float> obs(4);
  ASSERT_TRUE(env->SetState(std::vector<double>{2.39, 1.0, 0.0, 0.0}, obs).ok());
  StepResult r = env->Step(1, obs);
  ASSERT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 1.0);
  r = env->Step(1, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 0.0);
  env->Reset(0, obs);
  EXPECT_FALSE(env->already_terminated());
}

// Issue 25 item 2: the probe's state (inside the old +-1e6) made the integrated angle about 1e14
// and the wrap loop never ended. Gymnasium clamps the velocities to +-4 pi and +-9 pi; SetState
// refuses anything beyond, naming the component and the range.
TEST(AcrobotTest, SetStateRefusesVelocitiesBeyondGymnasiumsClamps) {
  auto env = *MakeEnv("Acrobot-v1");
  std::vector<float> obs(6);
  absl::Status s = env->SetState(std::vector<double>{0.0, 0.0, 1e6, 1e6}, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("(Angular velocity of theta1)"), std::string::npos) << s;
  EXPECT_NE(s.message().find("allowed -12.566370614359172..12.566370614359172"), std::string::npos)
      << s;
  s = env->SetState(std::vector<double>{0.0, 0.0, 0.0, -29.0}, obs);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("(Angular velocity of theta2)"), std::string::npos) << s;
  EXPECT_NE(s.message().find("allowed -28.274333882308138..28.274333882308138"), std::string::npos)
      << s;
  EXPECT_TRUE(
      env->SetState(std::vector<double>{0.0, 0.0, Acrobot::kMaxVel1, -Acrobot::kMaxVel2}, obs)
          .ok());
}

// Issue 25 item 2: angles are periodic, so any angle within the numeric bound is accepted and one
// step wraps it into [-pi, pi] at once (the old loop ran 2 pi at a time: 1e5 turns here).
TEST(AcrobotTest, StepFromHugeAnglesWrapsOnceAndFinishes) {
  std::shared_ptr<Env> env = *MakeEnv("Acrobot-v1");
  auto state = std::make_shared<std::vector<double>>();
  const bool finished = FinishesWithin(std::chrono::seconds(5), [env, state] {
    std::vector<float> obs(6);
    for (double angle : {1e6, -1e6, 654321.5}) {
      if (!env->SetState(std::vector<double>{angle, -angle, Acrobot::kMaxVel1, Acrobot::kMaxVel2},
                         obs)
               .ok()) {
        return;
      }
      env->Step(2, obs);
    }
    *state = env->GetState();
  });
  ASSERT_TRUE(finished);
  ASSERT_EQ(state->size(), 4u);
  EXPECT_LE(std::abs((*state)[0]), Acrobot::kPi);
  EXPECT_LE(std::abs((*state)[1]), Acrobot::kPi);
}

// numpy's % on doubles: floor modulo with the divisor's sign, and Gymnasium's angle_normalize.
TEST(PendulumTest, FloorModAndAngleNormalizeFollowNumpy) {
  EXPECT_EQ(Pendulum::FloorMod(-1.0, 3.0), 2.0);
  EXPECT_EQ(Pendulum::FloorMod(1.0, -3.0), -2.0);
  EXPECT_EQ(Pendulum::FloorMod(7.0, 3.5), 0.0);
  EXPECT_FALSE(std::signbit(Pendulum::FloorMod(-7.0, 3.5)));  // numpy gives +0.0 for y > 0
  EXPECT_EQ(Pendulum::NormalizeAngle(0.0), 0.0);
  EXPECT_EQ(Pendulum::NormalizeAngle(Pendulum::kPi), -Pendulum::kPi);  // [-pi, pi)
  EXPECT_NEAR(Pendulum::NormalizeAngle(3 * Pendulum::kPi + 0.5), -Pendulum::kPi + 0.5, 1e-12);
}

// Upright and still with no torque: cost 0, and the pendulum stays put.
TEST(PendulumTest, UprightRestIsAnEquilibriumWithZeroCost) {
  auto env = *MakeEnv("Pendulum-v1");
  std::vector<float> obs(3);
  ASSERT_TRUE(env->SetState(std::vector<double>{0.0, 0.0}, obs).ok());
  const std::vector<float> zero = {0.f};
  const StepResult r = env->Step(zero, obs);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(env->GetState(), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(obs, (std::vector<float>{1.f, 0.f, 0.f}));
}

// The torque is clipped to 2 in the dynamics and the cost: 5 and 2 give the same step.
TEST(PendulumTest, TorqueIsClippedInDynamicsAndCost) {
  auto a = *MakeEnv("Pendulum-v1");
  auto b = *MakeEnv("Pendulum-v1");
  std::vector<float> obs_a(3), obs_b(3);
  ASSERT_TRUE(a->SetState(std::vector<double>{1.0, 0.5}, obs_a).ok());
  ASSERT_TRUE(b->SetState(std::vector<double>{1.0, 0.5}, obs_b).ok());
  const std::vector<float> five = {5.f}, two = {2.f};
  EXPECT_EQ(a->Step(five, obs_a).reward, b->Step(two, obs_b).reward);
  EXPECT_EQ(a->GetState(), b->GetState());
}

// MountainCarContinuous clips the force in the dynamics but charges the unclipped action.
TEST(MountainCarContinuousTest, RewardChargesTheUnclippedAction) {
  auto a = *MakeEnv("MountainCarContinuous-v0");
  auto b = *MakeEnv("MountainCarContinuous-v0");
  std::vector<float> obs_a(2), obs_b(2);
  ASSERT_TRUE(a->SetState(std::vector<double>{-0.5, 0.0}, obs_a).ok());
  ASSERT_TRUE(b->SetState(std::vector<double>{-0.5, 0.0}, obs_b).ok());
  const std::vector<float> three = {3.f}, one = {1.f};
  EXPECT_DOUBLE_EQ(a->Step(three, obs_a).reward, -0.9);
  EXPECT_DOUBLE_EQ(b->Step(one, obs_b).reward, -0.1);
  EXPECT_EQ(a->GetState(), b->GetState());
  // The stored state is float32 after a step.
  for (double v : a->GetState()) EXPECT_EQ(v, static_cast<double>(static_cast<float>(v)));
}

TEST(MountainCarContinuousTest, ReachingTheGoalTerminatesWithTheBonus) {
  auto env = *MakeEnv("MountainCarContinuous-v0");
  std::vector<float> obs(2);
  ASSERT_TRUE(env->SetState(std::vector<double>{0.44, 0.05}, obs).ok());
  const std::vector<float> zero = {0.f};
  const StepResult r = env->Step(zero, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 100.0);
}

}  // namespace
}  // namespace xrl::envs
