#include "core/envs/registry.h"

#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/envs/acrobot.h"
#include "core/envs/cartpole.h"
#include "core/envs/mountain_car.h"
#include "core/envs/mountain_car_continuous.h"
#include "core/envs/pendulum.h"
#include "core/util/quote.h"

namespace xrl::envs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Every state component within +-kMaxStateMagnitude: for dynamics that clamp (MountainCar's
// velocity, Pendulum's speed) or bound nothing (CartPole) before a step's plain arithmetic.
void SetNumericStateBounds(EnvSpec& spec) {
  spec.state_low.assign(spec.state_names.size(), -kMaxStateMagnitude);
  spec.state_high.assign(spec.state_names.size(), kMaxStateMagnitude);
}

std::vector<EnvSpec> BuildSpecs() {
  std::vector<EnvSpec> specs;

  EnvSpec cartpole;
  cartpole.id = "CartPole-v1";
  const float x_high = static_cast<float>(CartPole::kXThreshold * 2);
  const float th_high = static_cast<float>(CartPole::kThetaThreshold * 2);
  cartpole.observation_space = {{-x_high, -kInf, -th_high, -kInf}, {x_high, kInf, th_high, kInf}};
  cartpole.action_space = {2};
  cartpole.max_episode_steps = 500;
  cartpole.reward_threshold = 475.0;
  cartpole.max_step_reward = 1.0;
  cartpole.observation_names = {"Cart Position", "Cart Velocity", "Pole Angle",
                                "Pole Angular Velocity"};
  cartpole.action_names = {"Push cart to the left", "Push cart to the right"};
  cartpole.state_names = cartpole.observation_names;
  SetNumericStateBounds(cartpole);
  specs.push_back(cartpole);

  EnvSpec mountain_car;
  mountain_car.id = "MountainCar-v0";
  mountain_car.observation_space = {
      {static_cast<float>(MountainCar::kMinPosition), static_cast<float>(-MountainCar::kMaxSpeed)},
      {static_cast<float>(MountainCar::kMaxPosition), static_cast<float>(MountainCar::kMaxSpeed)}};
  mountain_car.action_space = {3};
  mountain_car.max_episode_steps = 200;
  mountain_car.reward_threshold = -110.0;
  mountain_car.max_step_reward = -1.0;  // every step, the one reaching the flag included
  mountain_car.observation_names = {"Position", "Velocity"};
  mountain_car.action_names = {"Accelerate to the left", "Don't accelerate",
                               "Accelerate to the right"};
  mountain_car.state_names = mountain_car.observation_names;
  SetNumericStateBounds(mountain_car);
  specs.push_back(mountain_car);

  EnvSpec acrobot;
  acrobot.id = "Acrobot-v1";
  const float v1 = static_cast<float>(Acrobot::kMaxVel1);
  const float v2 = static_cast<float>(Acrobot::kMaxVel2);
  acrobot.observation_space = {{-1.f, -1.f, -1.f, -1.f, -v1, -v2}, {1.f, 1.f, 1.f, 1.f, v1, v2}};
  acrobot.action_space = {3};
  acrobot.max_episode_steps = 500;
  acrobot.reward_threshold = -100.0;
  acrobot.max_step_reward = 0.0;  // -1 per step, 0 on the terminal one
  acrobot.observation_names = {"Cosine of theta1",           "Sine of theta1",
                               "Cosine of theta2",           "Sine of theta2",
                               "Angular velocity of theta1", "Angular velocity of theta2"};
  acrobot.action_names = {"Apply -1 torque to the actuated joint",
                          "Apply 0 torque to the actuated joint",
                          "Apply +1 torque to the actuated joint"};
  acrobot.state_names = {"theta1", "theta2", "Angular velocity of theta1",
                         "Angular velocity of theta2"};
  // Any angle (a step wraps it into [-pi, pi]); velocities within Gymnasium's clamps: RK4
  // integrates them before the clamp, and beyond it the integrated angles explode (1e6 gave 1e14).
  acrobot.state_low = {-kMaxStateMagnitude, -kMaxStateMagnitude, -Acrobot::kMaxVel1,
                       -Acrobot::kMaxVel2};
  acrobot.state_high = {kMaxStateMagnitude, kMaxStateMagnitude, Acrobot::kMaxVel1,
                        Acrobot::kMaxVel2};
  specs.push_back(acrobot);
  return specs;
}

std::vector<EnvSpec> BuildContinuousSpecs() {
  std::vector<EnvSpec> specs;

  EnvSpec pendulum;
  pendulum.id = "Pendulum-v1";
  const float max_speed = static_cast<float>(Pendulum::kMaxSpeed);
  pendulum.observation_space = {{-1.f, -1.f, -max_speed}, {1.f, 1.f, max_speed}};
  const float max_torque = static_cast<float>(Pendulum::kMaxTorque);
  pendulum.action_box = {{-max_torque}, {max_torque}};
  pendulum.max_episode_steps = 200;
  pendulum.has_reward_threshold = false;  // Gymnasium registers none
  pendulum.max_step_reward = 0.0;         // minus a cost
  pendulum.observation_names = {"Cosine of theta", "Sine of theta", "Angular velocity"};
  pendulum.action_names = {"Torque"};
  pendulum.state_names = {"theta", "Angular velocity"};
  SetNumericStateBounds(pendulum);
  specs.push_back(pendulum);

  EnvSpec car;
  car.id = "MountainCarContinuous-v0";
  using Mcc = MountainCarContinuous;
  car.observation_space = {
      {static_cast<float>(Mcc::kMinPosition), static_cast<float>(-Mcc::kMaxSpeed)},
      {static_cast<float>(Mcc::kMaxPosition), static_cast<float>(Mcc::kMaxSpeed)}};
  car.action_box = {{static_cast<float>(Mcc::kMinAction)}, {static_cast<float>(Mcc::kMaxAction)}};
  car.max_episode_steps = 999;
  car.reward_threshold = 90.0;
  car.max_step_reward = 100.0;  // the goal's reward, minus an action cost
  car.observation_names = {"Position", "Velocity"};
  car.action_names = {"Force"};
  car.state_names = car.observation_names;
  SetNumericStateBounds(car);
  specs.push_back(car);
  return specs;
}

std::string KnownIds() {
  std::vector<std::string> ids;
  for (const EnvSpec& spec : RegisteredEnvs()) ids.push_back(spec.id);
  for (const EnvSpec& spec : ContinuousEnvs()) ids.push_back(spec.id);
  return absl::StrJoin(ids, ", ");
}

}  // namespace

const std::vector<EnvSpec>& RegisteredEnvs() {
  static const std::vector<EnvSpec>* const specs = new std::vector<EnvSpec>(BuildSpecs());
  return *specs;
}

const std::vector<EnvSpec>& ContinuousEnvs() {
  static const std::vector<EnvSpec>* const specs = new std::vector<EnvSpec>(BuildContinuousSpecs());
  return *specs;
}

absl::StatusOr<const EnvSpec*> FindEnv(std::string_view id) {
  for (const EnvSpec& spec : RegisteredEnvs()) {
    if (spec.id == id) return &spec;
  }
  for (const EnvSpec& spec : ContinuousEnvs()) {
    if (spec.id == id) return &spec;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown environment ", util::Quote(absl::string_view(id.data(), id.size())),
                   "; known environments: ", KnownIds()));
}

absl::StatusOr<std::unique_ptr<Env>> MakeEnv(std::string_view id) {
  absl::StatusOr<const EnvSpec*> spec = FindEnv(id);
  if (!spec.ok()) return spec.status();
  const EnvSpec& s = **spec;
  if (s.id == "CartPole-v1") return std::make_unique<CartPole>(s);
  if (s.id == "MountainCar-v0") return std::make_unique<MountainCar>(s);
  if (s.id == "Acrobot-v1") return std::make_unique<Acrobot>(s);
  if (s.id == "Pendulum-v1") return std::make_unique<Pendulum>(s);
  return std::make_unique<MountainCarContinuous>(s);
}

}  // namespace xrl::envs
