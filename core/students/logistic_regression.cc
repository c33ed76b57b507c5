#include "core/students/logistic_regression.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// Objective, gradient and Hessian of the penalised loss at theta, for design matrix xa
// (n x (d+1), last column ones) and targets as class positions 0..k-1 among the present classes.
// Binary (k == 2) uses one row of parameters; multinomial k rows. Parameters are laid out row by
// row: [w_row0 (d), b_row0, w_row1, b_row1, ...].
struct Problem {
  const Eigen::MatrixXd& xa;
  const std::vector<int>& target;
  const Eigen::VectorXd& sample_weight;
  double C;
  int k;                   // present classes
  Eigen::VectorXd sign;    // binary: +1 for the higher class, -1 for the lower
  Eigen::MatrixXd onehot;  // multinomial: n x k indicator of each row's class
  // Scratch reused by every GradientHessian call.
  mutable Eigen::ArrayXd curvature_scratch;
  mutable Eigen::MatrixXd weighted_scratch;

  // Row-wise log(sum(exp(z))), computed stably.
  static Eigen::ArrayXd LogSumExp(const Eigen::MatrixXd& z) {
    const Eigen::ArrayXd zmax = z.rowwise().maxCoeff().array();
    return zmax + (z.array().colwise() - zmax).exp().rowwise().sum().log();
  }
  int rows() const { return k == 2 ? 1 : k; }
  int d1() const { return static_cast<int>(xa.cols()); }

  double Value(const Eigen::VectorXd& theta) const {
    const Eigen::Map<const Eigen::MatrixXd> p(theta.data(), d1(), rows());
    const Eigen::MatrixXd z = xa * p;  // n x rows
    double loss = 0.0;
    if (k == 2) {
      // log(1 + exp(m)) = max(m, 0) + log(1 + exp(-|m|)) with m = -y z, vectorised (the
      // objective only steers the line search; log instead of log1p loses < 1e-16 per sample).
      const Eigen::ArrayXd m = -sign.array() * z.col(0).array();
      loss = (sample_weight.array() * (m.max(0.0) + (1.0 + (-m.abs()).exp()).log())).sum();
    }
    if (k > 2) {
      const Eigen::ArrayXd lse = LogSumExp(z);
      const Eigen::ArrayXd picked = (z.array() * onehot.array()).rowwise().sum();
      loss = (sample_weight.array() * (lse - picked)).sum();
    }
    return C * loss + 0.5 * p.topRows(d1() - 1).squaredNorm();
  }

  void GradientHessian(const Eigen::VectorXd& theta, Eigen::VectorXd* g, Eigen::MatrixXd* h) const {
    const int n = static_cast<int>(xa.rows());
    const int r = rows();
    const int d = d1();
    const Eigen::Map<const Eigen::MatrixXd> p(theta.data(), d, r);
    const Eigen::MatrixXd z = xa * p;
    Eigen::MatrixXd prob(n, r), resid(n, r);
    if (k == 2) {
      prob.col(0) = (1.0 + (-z.col(0).array()).exp()).inverse().matrix();
      resid.col(0) = prob.col(0) - (0.5 * (sign.array() + 1.0)).matrix();
    }
    if (k > 2) {
      const Eigen::ArrayXd lse = LogSumExp(z);
      prob = (z.array().colwise() - lse).exp().matrix();
      resid = prob - onehot;
    }
    g->resize(d * r);
    h->setZero(d * r, d * r);
    for (int a = 0; a < r; ++a) {
      const Eigen::VectorXd wr = (resid.col(a).array() * sample_weight.array()).matrix();
      g->segment(a * d, d) = C * (xa.transpose() * wr);
      g->segment(a * d, d - 1) += p.col(a).head(d - 1);
      // Blocks (a, b) and (b, a) are equal: compute b >= a and mirror.
      for (int b = a; b < r; ++b) {
        if (k == 2) {
          curvature_scratch = prob.col(0).array() * (1.0 - prob.col(0).array());
        } else {
          curvature_scratch = prob.col(a).array() * ((a == b ? 1.0 : 0.0) - prob.col(b).array());
        }
        curvature_scratch *= sample_weight.array();
        weighted_scratch = xa.array().colwise() * curvature_scratch;
        h->block(a * d, b * d, d, d).noalias() = C * (xa.transpose() * weighted_scratch);
        if (b != a) h->block(b * d, a * d, d, d) = h->block(a * d, b * d, d, d).transpose();
      }
      h->block(a * d, a * d, d - 1, d - 1).diagonal().array() += 1.0;
    }
  }
};

}  // namespace

absl::Status LogRegOptions::Validate() const {
  if (!(C > 0.0 && C <= 1e12)) {
    return absl::InvalidArgumentError(
        absl::StrCat("C = ", C, " is out of range: allowed (0, 1e12]"));
  }
  if (max_iter < 1 || max_iter > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_iter = ", max_iter, " is out of range: allowed 1..1000"));
  }
  if (!(tol > 0.0 && tol < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("tol = ", tol, " is out of range: allowed (0, 1)"));
  }
  return absl::OkStatus();
}

nlohmann::json ToJson(const LogRegOptions& o) {
  return {{"C", o.C}, {"standardize", o.standardize}, {"max_iter", o.max_iter}, {"tol", o.tol}};
}

absl::Status ApplyJson(const nlohmann::json& j, LogRegOptions* o) {
  LogRegOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("C", &read.C);
  r.ReadOptional("standardize", &read.standardize);
  r.ReadOptional("max_iter", &read.max_iter);
  r.ReadOptional("tol", &read.tol);
  r.RejectUnknownKeys();
  if (r.ok()) *o = read;
  return r.status();
}

double LogisticRegression::Transform(int feature, float x) const {
  if (mean_.empty()) return x;
  return (static_cast<double>(x) - mean_[feature]) / scale_[feature];
}

Eigen::VectorXd LogisticRegression::Logits(std::span<const float> obs) const {
  Eigen::VectorXd x(obs_dim_);
  for (int j = 0; j < obs_dim_; ++j) x[j] = Transform(j, obs[j]);
  const int k = static_cast<int>(classes_.size());
  Eigen::VectorXd logits = Eigen::VectorXd::Zero(k);
  if (k == 1) return logits;
  const Eigen::VectorXd z = coef_ * x + intercept_;
  if (k == 2) {
    logits[1] = z[0];
  } else {
    logits = z;
  }
  return logits;
}

int LogisticRegression::Act(std::span<const float> obs) const {
  const Eigen::VectorXd logits = Logits(obs);
  int best = 0;
  for (int c = 1; c < logits.size(); ++c) {
    if (logits[c] > logits[best]) best = c;
  }
  return classes_[best];
}

void LogisticRegression::ActionProbabilities(std::span<const float> obs,
                                             std::span<double> probs) const {
  const Eigen::VectorXd logits = Logits(obs);
  const Eigen::VectorXd e = (logits.array() - logits.maxCoeff()).exp();
  std::fill(probs.begin(), probs.end(), 0.0);
  for (int c = 0; c < logits.size(); ++c) probs[classes_[c]] = e[c] / e.sum();
}

LogisticRegression::Contributions LogisticRegression::Explain(std::span<const float> obs) const {
  Contributions out;
  out.classes = classes_;
  const Eigen::VectorXd logits = Logits(obs);
  out.logits.assign(logits.data(), logits.data() + logits.size());
  const int k = static_cast<int>(classes_.size());
  out.intercepts.assign(k, 0.0);
  out.per_feature.assign(k, std::vector<double>(obs_dim_, 0.0));
  for (int row = 0; row < coef_.rows(); ++row) {
    const int c = k == 2 ? 1 : row;
    out.intercepts[c] = intercept_[row];
    for (int j = 0; j < obs_dim_; ++j) out.per_feature[c][j] = coef_(row, j) * Transform(j, obs[j]);
  }
  return out;
}

std::vector<double> LogisticRegression::FeatureImportances() const {
  std::vector<double> importance(obs_dim_, 0.0);
  for (int row = 0; row < coef_.rows(); ++row) {
    for (int j = 0; j < obs_dim_; ++j) {
      importance[j] += std::abs(coef_(row, j)) * (standardized() ? 1.0 : feature_std_[j]);
    }
  }
  double total = 0.0;
  for (double v : importance) total += v;
  if (total > 0.0) {
    for (double& v : importance) v /= total;
  }
  return importance;
}

nlohmann::json LogisticRegression::ToJson() const {
  std::vector<std::vector<double>> coef(coef_.rows(), std::vector<double>(coef_.cols()));
  for (int r = 0; r < coef_.rows(); ++r) {
    for (int c = 0; c < coef_.cols(); ++c) coef[r][c] = coef_(r, c);
  }
  return {
      {"format", "xrl.logistic_regression"},
      {"version", kFormatVersion},
      {"env_id", env_id_},
      {"obs_dim", obs_dim_},
      {"num_actions", num_actions_},
      {"classes", classes_},
      {"coef", coef},
      {"intercept", std::vector<double>(intercept_.data(), intercept_.data() + intercept_.size())},
      {"mean", mean_},
      {"scale", scale_},
      {"feature_std", feature_std_},
      {"iterations", iterations_}};
}

absl::StatusOr<LogisticRegression> LogisticRegression::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.logistic_regression", kFormatVersion, "logistic regression");
  LogisticRegression m;
  std::vector<std::vector<double>> coef;
  std::vector<double> intercept;
  r.Read("env_id", &m.env_id_);
  r.Read("obs_dim", &m.obs_dim_);
  r.Read("num_actions", &m.num_actions_);
  r.Read("classes", &m.classes_);
  r.Read("coef", &coef);
  r.Read("intercept", &intercept);
  r.Read("mean", &m.mean_);
  r.Read("scale", &m.scale_);
  r.Read("feature_std", &m.feature_std_);
  r.Read("iterations", &m.iterations_);
  if (!r.ok()) return r.status();

  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(m.env_id_);
  if (!spec.ok()) return spec.status();
  const int k = static_cast<int>(m.classes_.size());
  const size_t rows = k <= 2 ? (k == 2 ? 1 : 0) : k;
  bool ok = m.obs_dim_ == (*spec)->obs_dim() && m.num_actions_ == (*spec)->num_actions() &&
            k >= 1 && coef.size() == rows && intercept.size() == rows &&
            m.feature_std_.size() == static_cast<size_t>(m.obs_dim_) &&
            m.mean_.size() == m.scale_.size() &&
            (m.mean_.empty() || m.mean_.size() == static_cast<size_t>(m.obs_dim_));
  for (int i = 0; i < k; ++i) {
    // classes(): ascending and within the environment's actions.
    ok = ok && m.classes_[i] >= 0 && m.classes_[i] < m.num_actions_ &&
         (i == 0 || m.classes_[i - 1] < m.classes_[i]);
  }
  for (const auto& row : coef) ok = ok && row.size() == static_cast<size_t>(m.obs_dim_);
  for (double s : m.scale_) ok = ok && s > 0.0;  // Transform divides by it
  if (!ok) return absl::InvalidArgumentError("logistic regression fields are inconsistent");
  m.coef_.resize(rows, m.obs_dim_);
  m.intercept_.resize(rows);
  for (size_t i = 0; i < rows; ++i) {
    for (int c = 0; c < m.obs_dim_; ++c) m.coef_(i, c) = coef[i][c];
    m.intercept_[i] = intercept[i];
  }
  return m;
}

absl::StatusOr<LogisticRegression> FitLogisticRegression(const data::Dataset& data,
                                                         const LogRegOptions& options,
                                                         std::span<const double> weights,
                                                         const util::CancelToken* cancel) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  const int n = data.size();
  const int d = data.obs_dim;
  if (n == 0) return absl::InvalidArgumentError("cannot fit a logistic regression to zero rows");
  if (absl::Status s = data::ValidateWeights(data, weights); !s.ok()) return s;
  LogisticRegression m;
  m.env_id_ = data.env_id;
  m.obs_dim_ = d;
  m.num_actions_ = data.num_actions;
  const std::vector<int> counts = data.ClassCounts();
  std::vector<int> position(data.num_actions, -1);
  for (int a = 0; a < data.num_actions; ++a) {
    if (counts[a] > 0) {
      position[a] = static_cast<int>(m.classes_.size());
      m.classes_.push_back(a);
    }
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d), sd = Eigen::VectorXd::Zero(d);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) mean[j] += data.row(i)[j];
  }
  mean /= n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) {
      const double diff = data.row(i)[j] - mean[j];
      sd[j] += diff * diff;
    }
  }
  sd = (sd / n).cwiseSqrt();
  m.feature_std_.assign(sd.data(), sd.data() + d);
  if (options.standardize) {
    m.mean_.assign(mean.data(), mean.data() + d);
    m.scale_.resize(d);
    for (int j = 0; j < d; ++j) m.scale_[j] = sd[j] > 0 ? sd[j] : 1.0;
  }
  const int k = static_cast<int>(m.classes_.size());
  const int rows = k == 2 ? 1 : (k == 1 ? 0 : k);
  m.coef_ = Eigen::MatrixXd::Zero(rows, d);
  m.intercept_ = Eigen::VectorXd::Zero(rows);
  if (k == 1) return m;  // a single class: always predicted

  Eigen::MatrixXd xa(n, d + 1);
  std::vector<int> target(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) xa(i, j) = m.Transform(j, data.row(i)[j]);
    xa(i, d) = 1.0;
    target[i] = position[data.actions[i]];
  }
  Eigen::VectorXd sw = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < static_cast<int>(weights.size()); ++i) sw[i] = weights[i];
  Problem problem{xa, target, sw, options.C, k, {}, {}, {}, {}};
  if (k == 2) {
    problem.sign.resize(n);
    for (int i = 0; i < n; ++i) problem.sign[i] = target[i] == 1 ? 1.0 : -1.0;
  } else {
    problem.onehot = Eigen::MatrixXd::Zero(n, k);
    for (int i = 0; i < n; ++i) problem.onehot(i, target[i]) = 1.0;
  }

  Eigen::VectorXd theta = Eigen::VectorXd::Zero((d + 1) * rows);
  Eigen::VectorXd g;
  Eigen::MatrixXd h;
  double f = problem.Value(theta);
  // The tolerance applies to the gradient of the mean loss (as scikit-learn's), so it does not
  // shrink below rounding noise as the dataset grows.
  const double gradient_scale = std::max(1.0, options.C * sw.sum());
  for (int it = 0; it < options.max_iter; ++it) {
    if (cancel != nullptr && cancel->cancelled()) {
      return absl::CancelledError("cancelled while fitting the logistic regression");
    }
    problem.GradientHessian(theta, &g, &h);
    m.iterations_ = it;
    if (g.lpNorm<Eigen::Infinity>() < options.tol * gradient_scale) break;
    // The multinomial Hessian is singular along a common intercept shift: a minimum-norm solve.
    const Eigen::VectorXd step = h.completeOrthogonalDecomposition().solve(g);
    double t = 1.0;
    double f_new = problem.Value(theta - step);
    while (f_new > f - 1e-4 * t * g.dot(step) && t > 1e-10) {
      t *= 0.5;
      f_new = problem.Value(theta - t * step);
    }
    if (!(f_new < f)) break;  // no further decrease possible in double precision
    theta -= t * step;
    f = f_new;
    m.iterations_ = it + 1;
  }
  const Eigen::Map<const Eigen::MatrixXd> p(theta.data(), d + 1, rows);
  m.coef_ = p.topRows(d).transpose();
  m.intercept_ = p.row(d).transpose();
  return m;
}

}  // namespace xrl::students
