// Single-thread environment throughput: steps per second of each environment, auto-resetting
// episodes, actions drawn in advance from a fixed seed. Run: build/bin/env_bench
#include <benchmark/benchmark.h>

#include <vector>

#include "core/envs/registry.h"
#include "core/envs/vector_env.h"
#include "core/random/pcg64.h"

namespace {

std::vector<int> Actions(int num_actions) {
  xrl::random::Pcg64 rng(0);
  std::vector<int> actions(1 << 16);
  for (int& a : actions) a = static_cast<int>(rng.NextUint64() % num_actions);
  return actions;
}

void BM_EnvStep(benchmark::State& state, const char* id) {
  auto env = *xrl::envs::MakeEnv(id);
  const std::vector<int> actions = Actions(env->num_actions());
  std::vector<float> obs(env->obs_dim());
  env->Reset(0, obs);
  size_t t = 0;
  for (auto _ : state) {
    const xrl::envs::StepResult r = env->Step(actions[t++ & 0xffff], obs);
    if (r.terminated || r.truncated) env->Reset(std::nullopt, obs);
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_VectorEnvStep(benchmark::State& state, const char* id) {
  const int n = static_cast<int>(state.range(0));
  auto vec = *xrl::envs::VectorEnv::Create(id, n);
  const std::vector<int> pool = Actions(vec.spec().num_actions());
  vec.Reset(0);
  size_t t = 0;
  for (auto _ : state) {
    vec.Step({pool.data() + (t & 0x7fff), static_cast<size_t>(n)});
    t += n;
    benchmark::DoNotOptimize(vec.observations().data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}

BENCHMARK_CAPTURE(BM_EnvStep, CartPole_v1, "CartPole-v1");
BENCHMARK_CAPTURE(BM_EnvStep, MountainCar_v0, "MountainCar-v0");
BENCHMARK_CAPTURE(BM_EnvStep, Acrobot_v1, "Acrobot-v1");
BENCHMARK_CAPTURE(BM_VectorEnvStep, CartPole_v1, "CartPole-v1")->Arg(8);
BENCHMARK_CAPTURE(BM_VectorEnvStep, MountainCar_v0, "MountainCar-v0")->Arg(16);
BENCHMARK_CAPTURE(BM_VectorEnvStep, Acrobot_v1, "Acrobot-v1")->Arg(16);

}  // namespace

BENCHMARK_MAIN();
