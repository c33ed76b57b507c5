#include "core/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>

namespace xrl::nn {
namespace {

// With bias correction the first Adam step moves every parameter by lr * g / (|g| + eps').
TEST(AdamTest, FirstStepHasMagnitudeLearningRate) {
  Adam adam(3, AdamConfig{});
  Eigen::VectorXf p = Eigen::VectorXf::Zero(3);
  Eigen::VectorXf g(3);
  g << 2.0f, -0.5f, 1e-3f;
  adam.Step(p, g, 0.01);
  EXPECT_NEAR(p[0], -0.01, 1e-6);
  EXPECT_NEAR(p[1], 0.01, 1e-6);
  EXPECT_NEAR(p[2], -0.01 * 1e-3 / (1e-3 + 1e-5), 1e-6);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(AdamTest, MinimisesAQuadratic) {
  Adam adam(2, AdamConfig{});
  Eigen::VectorXf p(2);
  p << 3.0f, -2.0f;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::VectorXf g = 2.0f * p;  // gradient of |p|^2
    adam.Step(p, g, 0.01);
  }
  EXPECT_LT(p.norm(), 0.05);
}

TEST(ClipGradNormTest, ScalesJointNormDownOnly) {
  Eigen::VectorXf a(2), b(1);
  a << 3.0f, 0.0f;
  b << 4.0f;
  EXPECT_NEAR(ClipGradNorm({&a, &b}, 1.0), 5.0, 1e-6);
  EXPECT_NEAR(std::sqrt(a.squaredNorm() + b.squaredNorm()), 1.0, 1e-5);
  Eigen::VectorXf c(1);
  c << 0.5f;
  ClipGradNorm({&c}, 1.0);
  EXPECT_EQ(c[0], 0.5f);
}

}  // namespace
}  // namespace xrl::nn
