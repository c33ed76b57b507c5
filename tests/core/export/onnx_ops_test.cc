#include "core/export/onnx_ops.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace xrl::exports {
namespace {

using ::testing::HasSubstr;

OnnxTensor F(std::vector<int64_t> shape, std::vector<float> v) {
  OnnxTensor t;
  t.shape = std::move(shape);
  t.f = std::move(v);
  return t;
}
OnnxTensor I(std::vector<int64_t> shape, std::vector<int64_t> v) {
  OnnxTensor t;
  t.shape = std::move(shape);
  t.is_int = true;
  t.i = std::move(v);
  return t;
}

OnnxNodeParams P(OnnxOp op, int64_t opset = 17) {
  OnnxNodeParams p;
  p.op = op;
  p.opset = opset;
  return p;
}

absl::StatusOr<OnnxTensor> Eval(const OnnxNodeParams& p, std::vector<const OnnxTensor*> in) {
  OnnxTensor out;
  if (absl::Status s = EvalOnnxOp(p, in, &out); !s.ok()) return s;
  return out;
}

TEST(OnnxOpsTest, BinaryOpsBroadcastLikeNumpy) {
  const OnnxTensor a = F({2, 3}, {1, 2, 3, 4, 5, 6});
  const OnnxTensor row = F({3}, {10, 20, 30});
  const OnnxTensor col = F({2, 1}, {100, 200});
  absl::StatusOr<OnnxTensor> y = Eval(P(OnnxOp::kAdd), {&a, &row});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{11, 22, 33, 14, 25, 36}));
  y = Eval(P(OnnxOp::kSub), {&col, &a});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{99, 98, 97, 196, 195, 194}));
  const OnnxTensor two = I({}, {2});
  y = Eval(P(OnnxOp::kPow), {&row, &two});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{100, 400, 900}));
  const OnnxTensor bad = F({2}, {1, 2});
  EXPECT_THAT(Eval(P(OnnxOp::kMul), {&a, &bad}).status().message(), HasSubstr("do not broadcast"));
  const OnnxTensor zero = I({1}, {0}), seven = I({1}, {7});
  EXPECT_THAT(Eval(P(OnnxOp::kDiv), {&seven, &zero}).status().message(),
              HasSubstr("division by zero"));
}

TEST(OnnxOpsTest, ReductionsOverAxesWithAndWithoutKeepdims) {
  const OnnxTensor x = F({2, 3}, {1, 2, 3, 4, 5, 6});
  OnnxNodeParams sum = P(OnnxOp::kReduceSum, 11);
  sum.axes = {1};
  sum.has_axes = true;
  absl::StatusOr<OnnxTensor> y = Eval(sum, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{2, 1}));
  EXPECT_EQ(y->f, (std::vector<float>{6, 15}));
  // Opset 13: axes as an input; none given reduces everything.
  OnnxNodeParams sum13 = P(OnnxOp::kReduceSum, 13);
  sum13.keepdims = false;
  const OnnxTensor axes0 = I({1}, {0});
  y = Eval(sum13, {&x, &axes0});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{3}));
  EXPECT_EQ(y->f, (std::vector<float>{5, 7, 9}));
  y = Eval(sum13, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{21}));
  sum13.noop_with_empty_axes = true;
  y = Eval(sum13, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, x.f);

  OnnxNodeParams lse = P(OnnxOp::kReduceLogSumExp, 17);
  lse.axes = {-1};
  lse.has_axes = true;
  const OnnxTensor big = F({1, 2}, {1000.0f, 1000.0f});
  y = Eval(lse, {&big});
  ASSERT_TRUE(y.ok());
  EXPECT_NEAR(y->f[0], 1000.0 + std::log(2.0), 1e-3);  // no overflow
  y = Eval(lse, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_NEAR(y->f[1], std::log(std::exp(4.0) + std::exp(5.0) + std::exp(6.0)), 1e-5);
}

TEST(OnnxOpsTest, SliceWithNegativeStepsAndClampedBounds) {
  const OnnxTensor x = F({2, 4}, {0, 1, 2, 3, 4, 5, 6, 7});
  const OnnxTensor starts = I({1}, {-1}), ends = I({1}, {std::numeric_limits<int64_t>::min()}),
                   axes = I({1}, {1}), steps = I({1}, {-2});
  absl::StatusOr<OnnxTensor> y = Eval(P(OnnxOp::kSlice), {&x, &starts, &ends, &axes, &steps});
  ASSERT_TRUE(y.ok()) << y.status();
  EXPECT_EQ(y->shape, (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(y->f, (std::vector<float>{3, 1, 7, 5}));
  const OnnxTensor s0 = I({1}, {0}), e1 = I({1}, {1});
  y = Eval(P(OnnxOp::kSlice), {&x, &s0, &e1});  // axes default: 0..n-1
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{0, 1, 2, 3}));
  const OnnxTensor zero_step = I({1}, {0});
  EXPECT_THAT(Eval(P(OnnxOp::kSlice), {&x, &s0, &e1, &axes, &zero_step}).status().message(),
              HasSubstr("step is 0"));
}

TEST(OnnxOpsTest, GatherAndGatherElements) {
  const OnnxTensor x = F({2, 3}, {1, 2, 3, 4, 5, 6});
  const OnnxTensor idx = I({2}, {-1, 0});
  OnnxNodeParams g = P(OnnxOp::kGather);
  g.axis = 1;
  absl::StatusOr<OnnxTensor> y = Eval(g, {&x, &idx});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(y->f, (std::vector<float>{3, 1, 6, 4}));
  const OnnxTensor out_of_range = I({1}, {3});
  EXPECT_THAT(Eval(g, {&x, &out_of_range}).status().message(), HasSubstr("out of range"));
  const OnnxTensor el = I({2, 1}, {2, 0});
  OnnxNodeParams ge = P(OnnxOp::kGatherElements);
  ge.axis = 1;
  y = Eval(ge, {&x, &el});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->f, (std::vector<float>{3, 4}));
}

TEST(OnnxOpsTest, ShapeOpsExpandConstantOfShapeSqueezeUnsqueeze) {
  const OnnxTensor x = F({3, 1}, {1, 2, 3});
  const OnnxTensor wide = I({2}, {1, 3}), clash = I({2}, {2, 3});
  absl::StatusOr<OnnxTensor> y = Eval(P(OnnxOp::kExpand), {&x, &wide});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{3, 3}));  // broadcasting both ways
  EXPECT_THAT(Eval(P(OnnxOp::kExpand), {&x, &clash}).status().message(),
              HasSubstr("do not broadcast"));
  const OnnxTensor one_by = I({2}, {1, 2});
  y = Eval(P(OnnxOp::kExpand), {&x, &one_by});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{3, 2}));
  EXPECT_EQ(y->f, (std::vector<float>{1, 1, 2, 2, 3, 3}));
  OnnxNodeParams c = P(OnnxOp::kConstantOfShape);
  c.value = I({1}, {7});
  y = Eval(c, {&one_by});
  ASSERT_TRUE(y.ok());
  EXPECT_TRUE(y->is_int);
  EXPECT_EQ(y->i, (std::vector<int64_t>{7, 7}));
  const OnnxTensor axes = I({1}, {-1});
  y = Eval(P(OnnxOp::kSqueeze), {&x, &axes});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{3}));
  const OnnxTensor axes0 = I({1}, {0});
  EXPECT_THAT(Eval(P(OnnxOp::kSqueeze), {&x, &axes0}).status().message(),
              HasSubstr("only size-1 axes squeeze"));
  OnnxNodeParams u = P(OnnxOp::kUnsqueeze, 11);
  u.axes = {0, 3};
  u.has_axes = true;
  y = Eval(u, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->shape, (std::vector<int64_t>{1, 3, 1, 1}));
}

TEST(OnnxOpsTest, CastSaturatesAndMapsNanToZero) {
  const OnnxTensor x = F({4}, {2.7f, -2.7f, std::nanf(""), 1e30f});
  OnnxNodeParams c = P(OnnxOp::kCast);
  c.cast_to = onnx::TensorProto::INT64;
  absl::StatusOr<OnnxTensor> y = Eval(c, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->i, (std::vector<int64_t>{2, -2, 0, int64_t{1} << 62}));
  c.cast_to = onnx::TensorProto::FLOAT;
  const OnnxTensor back = *y;
  y = Eval(c, {&back});
  ASSERT_TRUE(y.ok());
  EXPECT_FALSE(y->is_int);
  EXPECT_EQ(y->f[0], 2.0f);
  c.cast_to = onnx::TensorProto::STRING;
  EXPECT_THAT(Eval(c, {&x}).status().message(), HasSubstr("is not supported"));
}

TEST(OnnxOpsTest, ActivationsAndShape) {
  const OnnxTensor x = F({1, 3}, {-2.0f, 0.0f, 1.5f});
  OnnxNodeParams elu = P(OnnxOp::kElu);
  elu.alpha = 0.5f;
  absl::StatusOr<OnnxTensor> y = Eval(elu, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_FLOAT_EQ(y->f[0], 0.5f * (std::exp(-2.0f) - 1.0f));
  EXPECT_EQ(y->f[2], 1.5f);
  OnnxNodeParams leaky = P(OnnxOp::kLeakyRelu);
  leaky.alpha = 0.01f;
  y = Eval(leaky, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_FLOAT_EQ(y->f[0], -0.02f);
  OnnxNodeParams shape = P(OnnxOp::kShape);
  shape.shape_start = -1;
  y = Eval(shape, {&x});
  ASSERT_TRUE(y.ok());
  EXPECT_EQ(y->i, (std::vector<int64_t>{3}));
}

TEST(OnnxOpsTest, EvaluatingAgainReusesTheOutputsStorage) {
  const OnnxTensor a = F({1, 4}, {1, 2, 3, 4});
  const OnnxTensor w = F({4, 3}, std::vector<float>(12, 0.5f));
  OnnxNodeParams gemm = P(OnnxOp::kGemm);
  gemm.activation = OnnxActivation::kTanh;
  OnnxTensor out;
  ASSERT_TRUE(EvalOnnxOp(gemm, std::vector<const OnnxTensor*>{&a, &w}, &out).ok());
  const float* data = out.f.data();
  const int64_t* shape = out.shape.data();
  ASSERT_TRUE(EvalOnnxOp(gemm, std::vector<const OnnxTensor*>{&a, &w}, &out).ok());
  EXPECT_EQ(out.f.data(), data);
  EXPECT_EQ(out.shape.data(), shape);
  EXPECT_FLOAT_EQ(out.f[0], std::tanh(5.0f));
}

TEST(OnnxOpsTest, SupportedOpsAreListedAlphabetically) {
  EXPECT_EQ(SupportedOnnxOps().rfind("Abs, Add, ArgMax, Cast, Clip, Concat, Constant,", 0), 0u);
  EXPECT_NE(FindOnnxOp("ReduceLogSumExp"), nullptr);
  EXPECT_EQ(FindOnnxOp("Tile"), nullptr);
}

}  // namespace
}  // namespace xrl::exports
