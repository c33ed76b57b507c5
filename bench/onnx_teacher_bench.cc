// Forward pass per observation: xrl's own PPO teacher (nn::Mlp) against the same teacher exported
// to ONNX (TeacherToOnnx) and imported back (OnnxPolicy, the interpreter imported teachers use).
// Teachers of SB3's default shape (64x64 Tanh, observation normaliser), weights orthogonal.
//   build/bin/onnx_teacher_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/envs/registry.h"
#include "core/export/onnx_policy.h"
#include "core/export/teacher_export.h"
#include "core/random/pcg64.h"

namespace {

using xrl::exports::OnnxPolicy;

xrl::rl::PpoTeacher MakeTeacher(const std::string& env_id) {
  const xrl::envs::EnvSpec& env = **xrl::envs::FindEnv(env_id);
  xrl::rl::PpoConfig config;
  config.env_id = env_id;
  xrl::random::Pcg64 rng(1);
  xrl::nn::Mlp actor(env.obs_dim(), {64, 64}, env.num_actions());
  actor.InitOrthogonal(rng, std::sqrt(2.0), 0.01);
  xrl::nn::Mlp critic(env.obs_dim(), {64, 64}, 1);
  critic.InitOrthogonal(rng, std::sqrt(2.0), 1.0);
  xrl::rl::ObservationNormalizer norm(env.obs_dim(), 10.0);
  std::vector<float> batch(static_cast<size_t>(env.obs_dim()) * 100);
  for (float& v : batch) v = static_cast<float>(rng.NextDouble());
  norm.Update(batch, 100);
  return xrl::rl::PpoTeacher(config, std::move(actor), std::move(critic), norm);
}

std::vector<std::vector<float>> Observations(int dim) {
  xrl::random::Pcg64 rng(2);
  std::vector<std::vector<float>> obs(256, std::vector<float>(static_cast<size_t>(dim)));
  for (auto& o : obs) {
    for (float& v : o) v = static_cast<float>(2.0 * rng.NextDouble() - 1.0);
  }
  return obs;
}

const char* EnvOf(int64_t index) {
  static const char* const kEnvs[] = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};
  return kEnvs[index];
}

void BM_NativeTeacherAct(benchmark::State& state) {
  const xrl::rl::PpoTeacher teacher = MakeTeacher(EnvOf(state.range(0)));
  const auto obs = Observations(teacher.obs_dim());
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(teacher.Act(obs[k++ % obs.size()]));
  }
  state.SetLabel(EnvOf(state.range(0)));
}

void BM_ImportedOnnxTeacherAct(benchmark::State& state) {
  const xrl::rl::PpoTeacher teacher = MakeTeacher(EnvOf(state.range(0)));
  const xrl::envs::EnvSpec& env = **xrl::envs::FindEnv(EnvOf(state.range(0)));
  absl::StatusOr<OnnxPolicy> imported =
      OnnxPolicy::FromBytes(*xrl::exports::TeacherToOnnx(teacher), env, {});
  if (!imported.ok()) {
    state.SkipWithError(std::string(imported.status().message()).c_str());
    return;
  }
  const auto obs = Observations(teacher.obs_dim());
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(imported->Act(obs[k++ % obs.size()]));
  }
  state.SetLabel(EnvOf(state.range(0)));
}

BENCHMARK(BM_NativeTeacherAct)->DenseRange(0, 2);
BENCHMARK(BM_ImportedOnnxTeacherAct)->DenseRange(0, 2);

}  // namespace

BENCHMARK_MAIN();
