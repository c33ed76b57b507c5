#include "core/tune/cmaes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace xrl::tune {
namespace {

double Rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (int i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
  }
  return f;
}

TEST(CmaesParametersTest, HansenDefaults) {
  // lambda = 4 + floor(3 ln n): 6 for n = 2, 10 for n = 10, 17 for n = 100.
  EXPECT_EQ(DefaultCmaesParameters(2).lambda, 6);
  EXPECT_EQ(DefaultCmaesParameters(10).lambda, 10);
  EXPECT_EQ(DefaultCmaesParameters(100).lambda, 17);
  EXPECT_EQ(DefaultCmaesParameters(3, 20).lambda, 20);
  for (int n : {1, 2, 5, 10, 40}) {
    const CmaesParameters p = DefaultCmaesParameters(n);
    EXPECT_EQ(p.mu, p.lambda / 2) << n;
    EXPECT_NEAR(p.weights.sum(), 1.0, 1e-12) << n;
    for (int i = 1; i < p.mu; ++i) EXPECT_LT(p.weights[i], p.weights[i - 1]) << n;
    EXPECT_GT(p.weights[p.mu - 1], 0.0) << n;
    EXPECT_GE(p.mu_eff, 1.0);
    EXPECT_LE(p.mu_eff, p.mu);
    EXPECT_NEAR(p.c_sigma, (p.mu_eff + 2) / (n + p.mu_eff + 5), 1e-15);
    EXPECT_GE(p.d_sigma, 1.0 + p.c_sigma - 1e-15);
    EXPECT_GT(p.c_1, 0.0);
    EXPECT_GT(p.c_mu, 0.0);
    EXPECT_LE(p.c_1 + p.c_mu, 1.0);
    EXPECT_GT(p.c_c, 0.0);
    EXPECT_LE(p.c_c, 1.0);
    EXPECT_GE(p.eigen_interval, 1);
  }
  // E|N(0, I)| ~ sqrt(n) (1 - 1/(4n) + 1/(21 n^2)): 0.8862 exact for n = 1, series 0.7976.
  EXPECT_NEAR(DefaultCmaesParameters(1).chi_n, 1.0 - 0.25 + 1.0 / 21.0, 1e-15);
  EXPECT_NEAR(DefaultCmaesParameters(100).chi_n, 9.975, 1e-3);
  // n = 2: weights ln(3.5) - ln i for i = 1..3, normalised.
  const CmaesParameters p2 = DefaultCmaesParameters(2);
  const double w1 = std::log(3.5), w2 = std::log(3.5) - std::log(2.0),
               w3 = std::log(3.5) - std::log(3.0);
  EXPECT_NEAR(p2.weights[0], w1 / (w1 + w2 + w3), 1e-15);
  EXPECT_NEAR(p2.weights[2], w3 / (w1 + w2 + w3), 1e-15);
}

TEST(CmaesTest, FindsTheMinimumOfAnIllScaledQuadratic) {
  const Eigen::VectorXd optimum = (Eigen::VectorXd(4) << 1.0, -2.0, 0.5, 3.0).finished();
  const CmaesObjective f = [&](const Eigen::VectorXd& x) {
    double s = 0.0;
    for (int i = 0; i < 4; ++i) s += std::pow(10.0, i) * (x[i] - optimum[i]) * (x[i] - optimum[i]);
    return s + 7.0;
  };
  CmaesOptions options;
  options.initial_sigma = 1.0;
  options.max_evaluations = 20000;
  auto r = MinimizeCmaes(f, Eigen::VectorXd::Zero(4), options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->best_value, 7.0, 1e-10);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r->best_x[i], optimum[i], 1e-5) << i;
  EXPECT_NE(r->stop, CmaesStop::kBudget);
  EXPECT_LT(r->evaluations, 20000);
}

class CmaesRosenbrockTest : public ::testing::TestWithParam<int> {};

TEST_P(CmaesRosenbrockTest, ReachesTheGlobalMinimumWithinTheBudget) {
  const int n = GetParam();
  CmaesOptions options;
  options.initial_sigma = 0.5;
  options.max_evaluations = 30000;
  options.target = 1e-10;
  options.seed = 1;
  auto r = MinimizeCmaes(Rosenbrock, Eigen::VectorXd::Zero(n), options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(r->best_value, 1e-6) << "stop " << CmaesStopName(r->stop);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r->best_x[i], 1.0, 1e-2) << i;
  EXPECT_EQ(r->stop, CmaesStop::kTarget);
  EXPECT_DOUBLE_EQ(Rosenbrock(r->best_x), r->best_value);
}

INSTANTIATE_TEST_SUITE_P(Dimensions, CmaesRosenbrockTest, ::testing::Values(2, 3, 4, 5));

TEST(CmaesTest, SameSeedSameRunBitForBit) {
  CmaesOptions options;
  options.max_evaluations = 600;
  options.seed = 42;
  std::vector<double> first, second;
  const auto run = [&](std::vector<double>* trace) {
    return MinimizeCmaes(
        [&](const Eigen::VectorXd& x) {
          const double v = Rosenbrock(x);
          trace->push_back(v);
          return v;
        },
        Eigen::VectorXd::Constant(3, -0.5), options);
  };
  auto a = run(&first);
  auto b = run(&second);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(first, second);
  EXPECT_EQ(a->best_x, b->best_x);
  EXPECT_EQ(a->best_value, b->best_value);
  EXPECT_EQ(a->final_mean, b->final_mean);
  EXPECT_EQ(a->final_sigma, b->final_sigma);
  options.seed = 43;
  std::vector<double> other;
  auto c = MinimizeCmaes(
      [&](const Eigen::VectorXd& x) {
        other.push_back(Rosenbrock(x));
        return other.back();
      },
      Eigen::VectorXd::Constant(3, -0.5), options);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(first, other);
}

// A cutoff objective that gives up on every point above the cutoff (returning a value just above
// it, far below the truth) runs exactly as the exact objective does: same points, same result.
TEST(CmaesTest, ACutoffObjectiveThatStopsEarlyGivesTheExactRun) {
  CmaesOptions options;
  options.max_evaluations = 900;
  options.seed = 7;
  options.tol_fun = 0.0;
  std::vector<Eigen::VectorXd> exact_points, cut_points;
  auto exact = MinimizeCmaes(
      [&](const Eigen::VectorXd& x) {
        exact_points.push_back(x);
        return Rosenbrock(x);
      },
      Eigen::VectorXd::Constant(4, -0.5), options);
  int stopped_early = 0, finite_cutoffs = 0;
  auto cut = MinimizeCmaes(
      [&](const Eigen::VectorXd& x, double cutoff) {
        cut_points.push_back(x);
        const double v = Rosenbrock(x);
        if (std::isfinite(cutoff)) ++finite_cutoffs;
        if (v <= cutoff) return v;
        ++stopped_early;
        return std::nextafter(cutoff, std::numeric_limits<double>::infinity());
      },
      Eigen::VectorXd::Constant(4, -0.5), options);
  ASSERT_TRUE(exact.ok() && cut.ok());
  EXPECT_GT(finite_cutoffs, 0);
  EXPECT_GT(stopped_early, 100);  // the test means something: most points were cut
  EXPECT_EQ(exact_points, cut_points);
  EXPECT_EQ(exact->best_x, cut->best_x);
  EXPECT_EQ(exact->best_value, cut->best_value);
  EXPECT_EQ(exact->final_mean, cut->final_mean);
  EXPECT_EQ(exact->final_sigma, cut->final_sigma);
  EXPECT_EQ(exact->generations, cut->generations);
  EXPECT_EQ(exact->stop, cut->stop);
}

// The cutoff is the generation's mu-th smallest value so far: +inf for the first mu points.
TEST(CmaesTest, TheCutoffIsTheMuThBestOfTheGenerationSoFar) {
  CmaesOptions options;
  options.population = 6;  // mu = 3
  options.max_evaluations = 6;
  std::vector<double> values, cutoffs;
  auto r = MinimizeCmaes(
      [&](const Eigen::VectorXd& x, double cutoff) {
        values.push_back(x.squaredNorm());
        cutoffs.push_back(cutoff);
        return values.back();
      },
      Eigen::VectorXd::Constant(2, 1.0), options);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(values.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    if (k < 3) {
      EXPECT_EQ(cutoffs[k], std::numeric_limits<double>::infinity()) << k;
      continue;
    }
    std::vector<double> seen(values.begin(), values.begin() + k);
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(cutoffs[k], seen[2]) << k;
  }
}

TEST(CmaesTest, NeverExceedsTheBudgetAndUsesItAll) {
  for (int64_t budget : {1, 5, 6, 37, 100}) {
    int calls = 0;
    CmaesOptions options;
    options.max_evaluations = budget;
    options.tol_fun = -1.0;  // never: only the budget ends this run
    options.tol_x = 0.0;
    auto r = MinimizeCmaes(
        [&](const Eigen::VectorXd& x) {
          ++calls;
          return x.squaredNorm() + 1.0;
        },
        Eigen::VectorXd::Ones(2), options);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(calls, budget);
    EXPECT_EQ(r->evaluations, budget);
    EXPECT_EQ(r->stop, CmaesStop::kBudget);
    EXPECT_EQ(r->generations, budget / 6);  // lambda = 6; a cut-short generation has no update
    EXPECT_GE(r->best_value, 1.0);
  }
}

TEST(CmaesTest, ReturnsTheBestEverPointNotTheLast) {
  std::vector<std::pair<double, Eigen::VectorXd>> seen;
  CmaesOptions options;
  options.max_evaluations = 300;
  auto r = MinimizeCmaes(
      [&](const Eigen::VectorXd& x) {
        const double v = std::sin(5.0 * x[0]) + 0.1 * x.squaredNorm();
        seen.push_back({v, x});
        return v;
      },
      Eigen::VectorXd::Constant(2, 2.0), options);
  ASSERT_TRUE(r.ok());
  const auto best = std::min_element(
      seen.begin(), seen.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  EXPECT_EQ(r->best_value, best->first);
  EXPECT_EQ(r->best_x, best->second);
}

TEST(CmaesTest, HonoursTheCancelToken) {
  util::CancelToken cancel;
  int calls = 0;
  CmaesOptions options;
  options.max_evaluations = 100000;
  options.tol_fun = -1.0;
  options.tol_x = 0.0;
  int generations = 0;
  auto r = MinimizeCmaes(
      [&](const Eigen::VectorXd& x) {
        if (++calls == 20) cancel.Cancel();
        return x.squaredNorm();
      },
      Eigen::VectorXd::Ones(2), options, &cancel,
      [&](const CmaesProgress& p) { generations = p.generation; });
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls, 24);  // the generation that cancelled finishes (lambda 6), no further one
  EXPECT_EQ(generations, 4);

  util::CancelToken before;
  before.Cancel();
  calls = 0;
  auto r2 = MinimizeCmaes([&](const Eigen::VectorXd&) { return ++calls; }, Eigen::VectorXd::Ones(2),
                          options, &before);
  EXPECT_EQ(r2.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls, 0);
}

TEST(CmaesTest, StopsOnAFlatObjective) {
  CmaesOptions options;
  options.max_evaluations = 100000;
  auto r =
      MinimizeCmaes([](const Eigen::VectorXd&) { return 3.0; }, Eigen::VectorXd::Zero(3), options);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->stop, CmaesStop::kTolFun);
  // Hansen's window: 10 + ceil(30 n / lambda) generations, lambda = 7 for n = 3.
  EXPECT_EQ(r->generations, 10 + 13);
}

TEST(CmaesTest, NanCountsAsInfeasible) {
  CmaesOptions options;
  options.max_evaluations = 2000;
  auto r = MinimizeCmaes(
      [](const Eigen::VectorXd& x) {
        return x[0] < 0.0 ? std::nan("") : (x[0] - 1.0) * (x[0] - 1.0) + x[1] * x[1];
      },
      Eigen::VectorXd::Constant(2, 0.5), options);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->best_x[0], 1.0, 1e-4);
}

TEST(CmaesTest, ValidateNamesTheField) {
  const auto message = [](const CmaesOptions& o) { return std::string(o.Validate().message()); };
  EXPECT_TRUE(CmaesOptions{}.Validate().ok());
  CmaesOptions o;
  o.population = 1;
  EXPECT_NE(message(o).find("population"), std::string::npos);
  o = {};
  o.initial_sigma = 0.0;
  EXPECT_NE(message(o).find("initial_sigma"), std::string::npos);
  o = {};
  o.max_evaluations = 0;
  EXPECT_NE(message(o).find("max_evaluations"), std::string::npos);
  o = {};
  o.tol_x = -1.0;
  EXPECT_NE(message(o).find("tol_x"), std::string::npos);
  o = {};
  o.tol_fun = std::nan("");
  EXPECT_NE(message(o).find("tol_fun"), std::string::npos);
  o = {};
  o.target = std::nan("");
  EXPECT_NE(message(o).find("target"), std::string::npos);

  const auto f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  EXPECT_EQ(MinimizeCmaes(f, Eigen::VectorXd(), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MinimizeCmaes(f, Eigen::VectorXd::Constant(2, std::nan("")), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace xrl::tune
