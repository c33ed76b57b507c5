// CMA-ES, the (mu/mu_w, lambda) covariance matrix adaptation evolution strategy, on Eigen: a
// derivative-free minimiser for objectives that are noisy, flat in places or discontinuous (the
// mean return of a tree as a function of its thresholds is piecewise constant).
//
// Parameters and updates follow N. Hansen, "The CMA Evolution Strategy: A Tutorial"
// (arXiv:1604.00772, 2016): population 4 + floor(3 ln n), log-rank recombination weights on the
// best half (positive weights only: no active CMA), cumulative step-size adaptation (c_sigma,
// d_sigma), rank-one (c_1, c_c, with the h_sigma stall) and rank-mu (c_mu) covariance updates, and
// the eigendecomposition of C renewed lazily, every max(1, floor(1 / (10 n (c_1 + c_mu))))
// generations.
//
// Why here and not a package: Debian 12 has no C or C++ CMA-ES library. `apt-cache policy
// libcmaes-dev` finds no such package (libcmaes is not packaged), `apt-cache search cmaes` lists
// only python3-cmaes 0.9.1 (a Python module), and NLopt (libnlopt-dev, packaged) has no CMA-ES.
// The algorithm is a few hundred lines on Eigen, which core/ already uses, and owning it lets the
// sampling run on our own generator (Pcg64), whatever the standard library.
#ifndef XRL_CORE_TUNE_CMAES_H_
#define XRL_CORE_TUNE_CMAES_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>

#include "absl/status/statusor.h"
#include "core/util/cancel_token.h"

namespace xrl::tune {

struct CmaesOptions {
  // Population size lambda: 0 picks Hansen's default 4 + floor(3 ln n); else 2..100000.
  int population = 0;
  // Initial step size sigma_0, in the units of x: finite, > 0. The optimum should lie within
  // about 3 sigma_0 of x0 in every coordinate.
  double initial_sigma = 0.3;
  // Objective evaluations allowed, 1..1e12. Never exceeded: a generation that does not fit is
  // sampled in full (so the generator's stream does not depend on the budget) but only its first
  // candidates are evaluated, and the run stops.
  int64_t max_evaluations = 10000;
  // Stop once sigma * max(sigma_i of C) and sigma * |p_c| are both below tol_x (>= 0; 0 never).
  double tol_x = 1e-12;
  // Stop once, over the last 10 + ceil(30 n / lambda) generations, the generations' best values
  // and the current generation's values each span at most tol_fun (finite; negative never). The
  // default stops on exactly flat stretches too, the usual end on a piecewise-constant objective.
  double tol_fun = 1e-12;
  // Stop as soon as a value <= target is seen (any double; -inf never).
  double target = -std::numeric_limits<double>::infinity();
  // Seeds the sampling; the same seed, options, x0 and objective give the same run bit for bit
  // (on one machine and build: Eigen's vectorisation may round differently elsewhere).
  uint64_t seed = 0;

  // InvalidArgumentError naming the first out-of-range field and its allowed range.
  absl::Status Validate() const;
};

enum class CmaesStop {
  kBudget,     // max_evaluations used up
  kTarget,     // a value <= target
  kTolX,       // the search distribution collapsed below tol_x
  kTolFun,     // the values stagnated within tol_fun
  kCondition,  // C became ill-conditioned (condition number > 1e14)
};
const char* CmaesStopName(CmaesStop stop);

// The strategy parameters for dimension n and population lambda (Hansen's Table 1 defaults).
struct CmaesParameters {
  int n = 0;
  int lambda = 0;
  int mu = 0;               // floor(lambda / 2) parents
  Eigen::VectorXd weights;  // mu positive weights, decreasing, summing to 1
  double mu_eff = 0.0;      // 1 / sum w_i^2
  double c_sigma = 0.0;     // step-size cumulation
  double d_sigma = 0.0;     // step-size damping
  double c_c = 0.0;         // rank-one cumulation
  double c_1 = 0.0;         // rank-one learning rate
  double c_mu = 0.0;        // rank-mu learning rate
  double chi_n = 0.0;       // E|N(0, I)|, Hansen's series approximation
  int eigen_interval = 1;   // generations between eigendecompositions of C
};

// Precondition: n >= 1; population 0 (the default 4 + floor(3 ln n)) or >= 2.
CmaesParameters DefaultCmaesParameters(int n, int population = 0);

// Reported after every generation.
struct CmaesProgress {
  int generation = 0;       // generations completed, from 1
  int64_t evaluations = 0;  // objective calls so far
  double best_value = 0.0;  // best-ever value
  double sigma = 0.0;       // step size after the generation's update
};

struct CmaesResult {
  Eigen::VectorXd best_x;  // the best-ever point evaluated (ties: the earliest)
  double best_value = 0.0;
  int64_t evaluations = 0;
  int generations = 0;  // generations whose update ran (a budget-cut last one is not counted)
  double final_sigma = 0.0;
  Eigen::VectorXd final_mean;
  CmaesStop stop = CmaesStop::kBudget;
};

// The function to minimise; called on the calling thread, one point at a time, in sampling
// order. It must return a finite value or +inf (an infeasible point); NaN is treated as +inf.
using CmaesObjective = std::function<double(const Eigen::VectorXd& x)>;

// An objective that may stop evaluating a point that cannot be selected. Called with `cutoff`, it
// returns f(x) exactly when f(x) <= cutoff, and may return any v with cutoff < v <= f(x) when
// f(x) > cutoff. MinimizeCmaes passes the mu-th smallest value of the generation so far (+inf
// until mu points are evaluated): a point above it can no longer be among the mu selected, nor
// the best, so the run is the one the exact objective gives (same points, same result, bit for
// bit) as long as tol_fun is 0 or negative; with tol_fun > 0 the flatness test sees the returned
// values and may stop sooner.
using CmaesCutoffObjective = std::function<double(const Eigen::VectorXd& x, double cutoff)>;

// Minimises `f` from the mean `x0` (1..10000 finite entries). x0 itself is not evaluated: the
// best-ever point is the best of the sampled ones. `cancel` (may be null) is checked before every
// generation: once set, returns CancelledError. `on_generation` (may be null) runs after every
// generation's update. InvalidArgumentError for bad options or x0.
absl::StatusOr<CmaesResult> MinimizeCmaes(
    const CmaesObjective& f, const Eigen::VectorXd& x0, const CmaesOptions& options,
    const util::CancelToken* cancel = nullptr,
    const std::function<void(const CmaesProgress&)>& on_generation = nullptr);

// The same with an objective that may stop early (see CmaesCutoffObjective).
absl::StatusOr<CmaesResult> MinimizeCmaes(
    const CmaesCutoffObjective& f, const Eigen::VectorXd& x0, const CmaesOptions& options,
    const util::CancelToken* cancel = nullptr,
    const std::function<void(const CmaesProgress&)>& on_generation = nullptr);

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_CMAES_H_
