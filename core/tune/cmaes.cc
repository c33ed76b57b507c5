#include "core/tune/cmaes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/random/pcg64.h"

namespace xrl::tune {
namespace {

// Standard normal deviates by Marsaglia's polar method on our own generator, so a seed gives the
// same stream on every standard library (std::normal_distribution is implementation-defined).
class NormalSampler {
 public:
  explicit NormalSampler(uint64_t seed) : rng_(seed) {}

  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0, v = 0.0, s = 0.0;
    do {
      u = 2.0 * rng_.NextDouble() - 1.0;
      v = 2.0 * rng_.NextDouble() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

 private:
  random::Pcg64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// max - min of `values`; 0 when they are all equal (including all +inf).
double Span(const std::vector<double>& values) {
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  if (*lo == *hi) return 0.0;
  return *hi - *lo;
}

constexpr double kMaxCondition = 1e14;

}  // namespace

absl::Status CmaesOptions::Validate() const {
  if (population != 0 && (population < 2 || population > 100000)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "population = ", population, " is out of range: allowed 0 (default) or 2..100000"));
  }
  if (!std::isfinite(initial_sigma) || initial_sigma <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_sigma = ", initial_sigma, " is out of range: allowed finite > 0"));
  }
  if (max_evaluations < 1 || max_evaluations > 1000000000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_evaluations = ", max_evaluations, " is out of range: allowed 1..1e12"));
  }
  if (!std::isfinite(tol_x) || tol_x < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("tol_x = ", tol_x, " is out of range: allowed finite >= 0"));
  }
  if (!std::isfinite(tol_fun)) {
    return absl::InvalidArgumentError(
        absl::StrCat("tol_fun = ", tol_fun, " is out of range: allowed finite"));
  }
  if (std::isnan(target)) {
    return absl::InvalidArgumentError("target = nan is out of range: allowed any non-NaN value");
  }
  return absl::OkStatus();
}

const char* CmaesStopName(CmaesStop stop) {
  switch (stop) {
    case CmaesStop::kBudget:
      return "budget";
    case CmaesStop::kTarget:
      return "target";
    case CmaesStop::kTolX:
      return "tol_x";
    case CmaesStop::kTolFun:
      return "tol_fun";
    case CmaesStop::kCondition:
      return "condition";
  }
  return "unknown";
}

CmaesParameters DefaultCmaesParameters(int n, int population) {
  CmaesParameters p;
  const double dn = n;
  p.n = n;
  p.lambda = population > 0 ? population : 4 + static_cast<int>(std::floor(3.0 * std::log(dn)));
  p.mu = p.lambda / 2;
  // w'_i = ln((lambda + 1) / 2) - ln i, positive for i <= mu; normalised to sum 1.
  p.weights.resize(p.mu);
  for (int i = 0; i < p.mu; ++i) {
    p.weights[i] = std::log((p.lambda + 1) / 2.0) - std::log(i + 1.0);
  }
  p.weights /= p.weights.sum();
  p.mu_eff = 1.0 / p.weights.squaredNorm();
  p.c_sigma = (p.mu_eff + 2.0) / (dn + p.mu_eff + 5.0);
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((p.mu_eff - 1.0) / (dn + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + p.mu_eff / dn) / (dn + 4.0 + 2.0 * p.mu_eff / dn);
  constexpr double kAlphaCov = 2.0;
  p.c_1 = kAlphaCov / ((dn + 1.3) * (dn + 1.3) + p.mu_eff);
  p.c_mu = std::min(1.0 - p.c_1, kAlphaCov * (p.mu_eff - 2.0 + 1.0 / p.mu_eff) /
                                     ((dn + 2.0) * (dn + 2.0) + kAlphaCov * p.mu_eff / 2.0));
  p.chi_n = std::sqrt(dn) * (1.0 - 1.0 / (4.0 * dn) + 1.0 / (21.0 * dn * dn));
  p.eigen_interval =
      std::max(1, static_cast<int>(std::floor(1.0 / (10.0 * dn * (p.c_1 + p.c_mu)))));
  return p;
}

absl::StatusOr<CmaesResult> MinimizeCmaes(
    const CmaesObjective& f, const Eigen::VectorXd& x0, const CmaesOptions& options,
    const util::CancelToken* cancel,
    const std::function<void(const CmaesProgress&)>& on_generation) {
  return MinimizeCmaes([&f](const Eigen::VectorXd& x, double /*cutoff*/) { return f(x); }, x0,
                       options, cancel, on_generation);
}

absl::StatusOr<CmaesResult> MinimizeCmaes(
    const CmaesCutoffObjective& f, const Eigen::VectorXd& x0, const CmaesOptions& options,
    const util::CancelToken* cancel,
    const std::function<void(const CmaesProgress&)>& on_generation) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const int n = static_cast<int>(x0.size());
  if (n < 1 || n > 10000) {
    return absl::InvalidArgumentError(absl::StrCat("x0 has ", n, " entries: allowed 1..10000"));
  }
  if (!x0.allFinite()) return absl::InvalidArgumentError("x0 has a non-finite entry");
  const CmaesParameters p = DefaultCmaesParameters(n, options.population);
  NormalSampler normal(options.seed);

  Eigen::VectorXd mean = x0;
  double sigma = options.initial_sigma;
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(n, n);
  // Invariant: c == b * diag(d)^2 * b^T as of the last decomposition; inv_sqrt_c == b d^-1 b^T.
  Eigen::MatrixXd b = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd inv_sqrt_c = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd p_sigma = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd p_c = Eigen::VectorXd::Zero(n);
  int last_eigen = 0;

  CmaesResult result;
  result.best_x = x0;
  result.best_value = std::numeric_limits<double>::infinity();
  const int window = 10 + static_cast<int>(std::ceil(30.0 * n / p.lambda));
  std::deque<double> best_history;

  Eigen::MatrixXd z(n, p.lambda), y(n, p.lambda), x(n, p.lambda);
  std::vector<double> values(p.lambda);
  std::vector<int> order(p.lambda);
  std::vector<double> smallest;
  smallest.reserve(p.mu + 1);
  for (int generation = 0;; ++generation) {
    if (cancel != nullptr && cancel->cancelled()) return absl::CancelledError("CMA-ES cancelled");
    // Sample the whole generation before evaluating, so the stream never depends on the budget.
    for (int k = 0; k < p.lambda; ++k) {
      for (int i = 0; i < n; ++i) z(i, k) = normal.Next();
    }
    y = b * d.asDiagonal() * z;
    x = (sigma * y).colwise() + mean;
    const int64_t left = options.max_evaluations - result.evaluations;
    const int count = static_cast<int>(std::min<int64_t>(p.lambda, left));
    bool hit_target = false;
    smallest.clear();  // the generation's mu smallest values so far, ascending
    for (int k = 0; k < count; ++k) {
      const Eigen::VectorXd candidate = x.col(k);
      const double cutoff = static_cast<int>(smallest.size()) == p.mu
                                ? smallest.back()
                                : std::numeric_limits<double>::infinity();
      double v = f(candidate, cutoff);
      if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
      values[k] = v;
      smallest.insert(std::upper_bound(smallest.begin(), smallest.end(), v), v);
      if (static_cast<int>(smallest.size()) > p.mu) smallest.pop_back();
      ++result.evaluations;
      if (v < result.best_value) {
        result.best_value = v;
        result.best_x = candidate;
      }
      if (v <= options.target) {
        hit_target = true;
        break;
      }
    }
    result.final_mean = mean;
    result.final_sigma = sigma;
    if (hit_target) {
      result.stop = CmaesStop::kTarget;
      return result;
    }
    if (count < p.lambda) {
      result.stop = CmaesStop::kBudget;
      return result;
    }

    // Selection and recombination: the mu best (ties: the earlier sample).
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b_index) { return values[a] < values[b_index]; });
    Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < p.mu; ++i) y_w += p.weights[i] * y.col(order[i]);
    mean += sigma * y_w;

    // Step-size path and the h_sigma stall of the rank-one path while |p_sigma| is large.
    p_sigma = (1.0 - p.c_sigma) * p_sigma +
              std::sqrt(p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff) * (inv_sqrt_c * y_w);
    const double p_sigma_norm = p_sigma.norm();
    const double correction = std::sqrt(1.0 - std::pow(1.0 - p.c_sigma, 2.0 * (generation + 1)));
    const bool h_sigma = p_sigma_norm / correction < (1.4 + 2.0 / (n + 1.0)) * p.chi_n;
    p_c = (1.0 - p.c_c) * p_c + (h_sigma ? std::sqrt(p.c_c * (2.0 - p.c_c) * p.mu_eff) : 0.0) * y_w;

    // Rank-one and rank-mu updates (the weights sum to 1).
    Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < p.mu; ++i) {
      const Eigen::VectorXd yi = y.col(order[i]);
      rank_mu.noalias() += p.weights[i] * yi * yi.transpose();
    }
    const double stall = h_sigma ? 0.0 : p.c_1 * p.c_c * (2.0 - p.c_c);
    c = (1.0 - p.c_1 - p.c_mu + stall) * c + p.c_1 * (p_c * p_c.transpose()) + p.c_mu * rank_mu;
    sigma *= std::exp((p.c_sigma / p.d_sigma) * (p_sigma_norm / p.chi_n - 1.0));
    result.generations = generation + 1;
    result.final_mean = mean;
    result.final_sigma = sigma;

    bool ill_conditioned = !std::isfinite(sigma) || sigma <= 0.0;
    if (!ill_conditioned && generation + 1 - last_eigen >= p.eigen_interval) {
      last_eigen = generation + 1;
      const Eigen::MatrixXd symmetric = 0.5 * (c + c.transpose());
      c = symmetric;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(c);
      const Eigen::VectorXd lambdas = eigen.eigenvalues();  // ascending
      if (eigen.info() != Eigen::Success || !(lambdas[0] > 0.0) ||
          lambdas[n - 1] > kMaxCondition * lambdas[0]) {
        ill_conditioned = true;
      } else {
        b = eigen.eigenvectors();
        d = lambdas.cwiseSqrt();
        inv_sqrt_c = b * d.cwiseInverse().asDiagonal() * b.transpose();
      }
    }

    if (on_generation) {
      on_generation({result.generations, result.evaluations, result.best_value, sigma});
    }
    if (ill_conditioned) {
      result.stop = CmaesStop::kCondition;
      return result;
    }
    best_history.push_back(values[order[0]]);
    if (static_cast<int>(best_history.size()) > window) best_history.pop_front();
    if (options.tol_fun >= 0.0 && static_cast<int>(best_history.size()) == window &&
        Span({best_history.begin(), best_history.end()}) <= options.tol_fun &&
        Span(values) <= options.tol_fun) {
      result.stop = CmaesStop::kTolFun;
      return result;
    }
    const double spread =
        sigma * std::max(c.diagonal().cwiseSqrt().maxCoeff(), p_c.cwiseAbs().maxCoeff());
    if (spread < options.tol_x) {
      result.stop = CmaesStop::kTolX;
      return result;
    }
  }
}

}  // namespace xrl::tune
