// Counterfactual explanations per call (core only; the RPC latency through xrld is measured
// separately): a depth-3/4 tree and a logistic regression fitted on the reference datasets, one
// call per iteration on observations cycling through the dataset's rows.
// Run from the repository root: build/bin/counterfactual_bench
// (XRL_REFERENCE_DIR overrides the dataset folder, default tests/testdata/reference).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "bench/reference_data.h"
#include "core/data/dataset_io.h"
#include "core/explain/counterfactual.h"
#include "core/explain/regions.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"

namespace {

using xrl::bench::Reference;

void BM_TreeCounterfactuals(benchmark::State& state, const char* env_id) {
  const xrl::data::Dataset& d = Reference(env_id);
  xrl::students::CartOptions options;
  options.max_depth = static_cast<int>(state.range(0));
  const auto tree = *xrl::students::FitCart(d, options);
  const std::vector<double> std_dev = d.FeatureStd();
  int i = 0;
  for (auto _ : state) {
    auto c = xrl::explain::TreeCounterfactuals(tree, d.row(i), std_dev);
    benchmark::DoNotOptimize(c);
    i = (i + 1) % d.size();
  }
}

void BM_LinearCounterfactuals(benchmark::State& state, const char* env_id) {
  const xrl::data::Dataset& d = Reference(env_id);
  xrl::students::LogRegOptions options;
  options.standardize = true;
  const auto model = *xrl::students::FitLogisticRegression(d, options);
  int i = 0;
  for (auto _ : state) {
    auto c = xrl::explain::LinearCounterfactuals(model, d.row(i), model.feature_std());
    benchmark::DoNotOptimize(c);
    i = (i + 1) % d.size();
  }
}

// A region query over the whole space with the dataset's shares (10,000 rows).
void BM_QueryRegions(benchmark::State& state, const char* env_id) {
  const xrl::data::Dataset& d = Reference(env_id);
  xrl::students::CartOptions options;
  options.max_depth = static_cast<int>(state.range(0));
  const auto tree = *xrl::students::FitCart(d, options);
  const xrl::explain::Box box = xrl::explain::Box::Unbounded(d.obs_dim);
  for (auto _ : state) {
    auto regions = xrl::explain::QueryRegions(tree, box, &d);
    benchmark::DoNotOptimize(regions);
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_TreeCounterfactuals, cartpole, "CartPole-v1")->Arg(3)->Arg(4);
BENCHMARK_CAPTURE(BM_TreeCounterfactuals, mountain_car, "MountainCar-v0")->Arg(3)->Arg(4);
BENCHMARK_CAPTURE(BM_LinearCounterfactuals, cartpole, "CartPole-v1");
BENCHMARK_CAPTURE(BM_LinearCounterfactuals, mountain_car, "MountainCar-v0");
BENCHMARK_CAPTURE(BM_QueryRegions, cartpole, "CartPole-v1")->Arg(3);

BENCHMARK_MAIN();
