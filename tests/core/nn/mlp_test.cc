#include "core/nn/mlp.h"

#include <gtest/gtest.h>

#include <cmath>

namespace xrl::nn {
namespace {

// Loss = sum(R .* f(X)) for a fixed random R, so dLoss/dOut = R.
double Loss(const MlpD& mlp, const Eigen::MatrixXd& x, const Eigen::MatrixXd& r) {
  Eigen::MatrixXd out;
  mlp.Forward(x, &out);
  return (out.array() * r.array()).sum();
}

void CheckGradient(Activation activation) {
  random::Pcg64 rng(1);
  MlpD mlp(3, {5, 4}, 2, activation);
  mlp.InitOrthogonal(rng, std::sqrt(2.0), 1.0);
  // Non-zero biases so every parameter matters.
  for (int i = 0; i < mlp.num_params(); ++i) mlp.params()[i] += 0.05 * (rng.NextDouble() - 0.5);
  Eigen::MatrixXd x(3, 7), r(2, 7);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = rng.NextDouble() * 2 - 1;
  for (int i = 0; i < r.size(); ++i) r.data()[i] = rng.NextDouble() * 2 - 1;

  MlpCache<double> cache;
  Eigen::MatrixXd out;
  mlp.Forward(x, &out, &cache);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(mlp.num_params());
  mlp.Backward(cache, r, &grad);

  const double h = 1e-6;
  for (int i = 0; i < mlp.num_params(); ++i) {
    const double saved = mlp.params()[i];
    mlp.params()[i] = saved + h;
    const double up = Loss(mlp, x, r);
    mlp.params()[i] = saved - h;
    const double down = Loss(mlp, x, r);
    mlp.params()[i] = saved;
    const double numeric = (up - down) / (2 * h);
    EXPECT_NEAR(grad[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "param " << i;
  }
}

TEST(MlpTest, TanhGradientMatchesFiniteDifferences) { CheckGradient(Activation::kTanh); }
TEST(MlpTest, ReluGradientMatchesFiniteDifferences) { CheckGradient(Activation::kRelu); }

TEST(MlpTest, BackwardAccumulates) {
  random::Pcg64 rng(2);
  MlpD mlp(2, {3}, 1);
  mlp.InitOrthogonal(rng, 1.0, 1.0);
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(2, 4), d = Eigen::MatrixXd::Ones(1, 4);
  MlpCache<double> cache;
  Eigen::MatrixXd out;
  mlp.Forward(x, &out, &cache);
  Eigen::VectorXd once = Eigen::VectorXd::Zero(mlp.num_params());
  mlp.Backward(cache, d, &once);
  Eigen::VectorXd twice = once;
  mlp.Backward(cache, d, &twice);
  EXPECT_TRUE(twice.isApprox(2 * once));
}

TEST(MlpTest, OrthogonalInitHasOrthonormalRowsTimesGain) {
  random::Pcg64 rng(3);
  MlpD mlp(4, {64, 64}, 2);
  mlp.InitOrthogonal(rng, std::sqrt(2.0), 0.01);
  // Layer 0 is 64 x 4: orthonormal columns times sqrt(2). Layer 2 is 2 x 64: rows times 0.01.
  const Eigen::Map<const Eigen::MatrixXd> w0(mlp.params().data(), 64, 4);
  EXPECT_TRUE((w0.transpose() * w0).isApprox(2.0 * Eigen::MatrixXd::Identity(4, 4), 1e-9));
  const int offset2 = (64 * 4 + 64) + (64 * 64 + 64);
  const Eigen::Map<const Eigen::MatrixXd> w2(mlp.params().data() + offset2, 2, 64);
  EXPECT_TRUE((w2 * w2.transpose()).isApprox(1e-4 * Eigen::MatrixXd::Identity(2, 2), 1e-9));
  // Biases start at zero.
  EXPECT_EQ(mlp.params().segment(64 * 4, 64).norm(), 0.0);
  EXPECT_EQ(mlp.num_params(), 64 * 4 + 64 + 64 * 64 + 64 + 2 * 64 + 2);
}

TEST(MlpTest, SameSeedSameInitialisation) {
  random::Pcg64 a(9), b(9);
  Mlp x(4, {8}, 2), y(4, {8}, 2);
  x.InitOrthogonal(a, 1.4, 0.01);
  y.InitOrthogonal(b, 1.4, 0.01);
  EXPECT_TRUE((x.params().array() == y.params().array()).all());
}

}  // namespace
}  // namespace xrl::nn
