#include "core/envs/registry.h"

#include <algorithm>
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

const EnvSpec* FindBuiltin(std::string_view id) {
  for (const EnvSpec& spec : RegisteredEnvs()) {
    if (spec.id == id) return &spec;
  }
  for (const EnvSpec& spec : ContinuousEnvs()) {
    if (spec.id == id) return &spec;
  }
  return nullptr;
}

std::unique_ptr<Env> MakeBuiltin(const EnvSpec& s) {
  if (s.id == "CartPole-v1") return std::make_unique<CartPole>(s);
  if (s.id == "MountainCar-v0") return std::make_unique<MountainCar>(s);
  if (s.id == "Acrobot-v1") return std::make_unique<Acrobot>(s);
  if (s.id == "Pendulum-v1") return std::make_unique<Pendulum>(s);
  return std::make_unique<MountainCarContinuous>(s);
}

}  // namespace

EnvRegistry& EnvRegistry::Global() {
  static EnvRegistry* const registry = new EnvRegistry();
  return *registry;
}

bool EnvRegistry::IsBuiltin(std::string_view id) { return FindBuiltin(id) != nullptr; }

std::string EnvRegistry::KnownIds() const {
  std::vector<std::string> ids;
  for (const EnvSpec& spec : RegisteredEnvs()) ids.push_back(spec.id);
  for (const EnvSpec& spec : ContinuousEnvs()) ids.push_back(spec.id);
  for (const auto& [id, entry] : entries_) ids.push_back(id);
  return absl::StrJoin(ids, ", ");
}

std::shared_ptr<const EnvEntry> EnvRegistry::Lookup(std::string_view id) const {
  {
    absl::ReaderMutexLock lock(&mu_);
    if (auto it = entries_.find(id); it != entries_.end()) return it->second;
  }
  if (!resolver_) return nullptr;
  std::optional<EnvEntry> resolved = resolver_(id);
  if (!resolved.has_value() || resolved->spec.id != id || !resolved->make_env) return nullptr;
  auto shared = std::make_shared<const EnvEntry>(*std::move(resolved));
  absl::MutexLock lock(&mu_);
  // Another thread may have added it meanwhile: keep the first.
  return entries_.try_emplace(shared->spec.id, shared).first->second;
}

void EnvRegistry::SetResolver(Resolver resolver) { resolver_ = std::move(resolver); }

absl::StatusOr<const EnvSpec*> EnvRegistry::Find(std::string_view id) const {
  if (const EnvSpec* spec = FindBuiltin(id); spec != nullptr) return spec;
  // Invariant: an entry's spec outlives it in retired_, so the pointer stays valid.
  if (std::shared_ptr<const EnvEntry> entry = Lookup(id); entry != nullptr) return &entry->spec;
  absl::ReaderMutexLock lock(&mu_);
  return absl::InvalidArgumentError(
      absl::StrCat("unknown environment ", util::Quote(absl::string_view(id.data(), id.size())),
                   "; known environments: ", KnownIds()));
}

absl::StatusOr<std::unique_ptr<Env>> EnvRegistry::Make(std::string_view id) const {
  if (const EnvSpec* spec = FindBuiltin(id); spec != nullptr) return MakeBuiltin(*spec);
  std::shared_ptr<const EnvEntry> entry = Lookup(id);
  if (entry == nullptr) return Find(id).status();
  // Outside the lock: a factory may dial another process.
  return entry->make_env(entry->spec);
}

absl::StatusOr<std::unique_ptr<BatchEnv>> EnvRegistry::MakeBatch(std::string_view id, int n) const {
  if (FindBuiltin(id) != nullptr) return std::unique_ptr<BatchEnv>();
  std::shared_ptr<const EnvEntry> entry = Lookup(id);
  if (entry == nullptr) return Find(id).status();
  if (!entry->make_batch) return std::unique_ptr<BatchEnv>();
  return entry->make_batch(entry->spec, n);
}

absl::Status EnvRegistry::Add(EnvEntry entry) {
  if (entry.spec.id.empty()) return absl::InvalidArgumentError("environment id is empty");
  if (IsBuiltin(entry.spec.id)) {
    return absl::InvalidArgumentError(absl::StrCat("environment id ", util::Quote(entry.spec.id),
                                                   " is a built-in environment's; choose another"));
  }
  if (!entry.make_env) {
    return absl::InvalidArgumentError(
        absl::StrCat("environment ", util::Quote(entry.spec.id), " has no factory"));
  }
  auto shared = std::make_shared<const EnvEntry>(std::move(entry));
  absl::MutexLock lock(&mu_);
  auto [it, inserted] = entries_.try_emplace(shared->spec.id, shared);
  // Invariant: a spec handed out stays alive (retired_), so a replaced entry is kept.
  if (!inserted) {
    retired_.push_back(std::move(it->second));
    it->second = std::move(shared);
  }
  return absl::OkStatus();
}

absl::Status EnvRegistry::Remove(std::string_view id) {
  if (IsBuiltin(id)) {
    return absl::InvalidArgumentError(
        absl::StrCat(util::Quote(absl::string_view(id.data(), id.size())),
                     " is a built-in environment and cannot be removed"));
  }
  absl::MutexLock lock(&mu_);
  auto it = entries_.find(id);
  if (it == entries_.end()) {
    return absl::NotFoundError(absl::StrCat("no registered environment ",
                                            util::Quote(absl::string_view(id.data(), id.size()))));
  }
  retired_.push_back(std::move(it->second));
  entries_.erase(it);
  return absl::OkStatus();
}

std::vector<std::pair<EnvSpec, std::string>> EnvRegistry::RuntimeEntries() const {
  std::vector<std::pair<EnvSpec, std::string>> out;
  {
    absl::ReaderMutexLock lock(&mu_);
    for (const auto& [id, entry] : entries_) out.emplace_back(entry->spec, entry->source);
  }
  return out;
}

const std::vector<EnvSpec>& RegisteredEnvs() {
  static const std::vector<EnvSpec>* const specs = new std::vector<EnvSpec>(BuildSpecs());
  return *specs;
}

const std::vector<EnvSpec>& ContinuousEnvs() {
  static const std::vector<EnvSpec>* const specs = new std::vector<EnvSpec>(BuildContinuousSpecs());
  return *specs;
}

absl::StatusOr<const EnvSpec*> FindEnv(std::string_view id) {
  return EnvRegistry::Global().Find(id);
}

absl::StatusOr<std::unique_ptr<Env>> MakeEnv(std::string_view id) {
  return EnvRegistry::Global().Make(id);
}

}  // namespace xrl::envs
