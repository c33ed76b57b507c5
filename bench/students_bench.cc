// Student fitting and evaluation speed on the reference datasets (10,000 rows each).
// Run from the repository root: build/bin/students_bench
// (XRL_REFERENCE_DIR overrides the dataset folder, default tests/testdata/reference).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "bench/reference_data.h"
#include "core/data/dataset_io.h"
#include "core/eval/evaluate.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"

namespace {

using xrl::bench::Reference;

void BM_FitTree(benchmark::State& state, const char* env_id) {
  const xrl::data::Dataset& d = Reference(env_id);
  xrl::students::CartOptions options;
  options.max_depth = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto tree = xrl::students::FitCart(d, options);
    benchmark::DoNotOptimize(tree);
  }
}

void BM_FitLogReg(benchmark::State& state, const char* env_id) {
  const xrl::data::Dataset& d = Reference(env_id);
  for (auto _ : state) {
    auto model = xrl::students::FitLogisticRegression(d, {});
    benchmark::DoNotOptimize(model);
  }
}

// Evaluation episodes per second of a depth-3 tree (100 episodes per iteration).
void BM_EvaluateTree(benchmark::State& state, const char* env_id) {
  xrl::students::CartOptions options;
  options.max_depth = 3;
  const auto tree = *xrl::students::FitCart(Reference(env_id), options);
  for (auto _ : state) {
    auto result = xrl::eval::Evaluate(tree, {100, 10000});
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * 100);
}

BENCHMARK_CAPTURE(BM_FitTree, CartPole_v1, "CartPole-v1")
    ->DenseRange(1, 4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitTree, MountainCar_v0, "MountainCar-v0")
    ->DenseRange(1, 4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitLogReg, CartPole_v1, "CartPole-v1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitLogReg, MountainCar_v0, "MountainCar-v0")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateTree, CartPole_v1, "CartPole-v1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EvaluateTree, MountainCar_v0, "MountainCar-v0")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
