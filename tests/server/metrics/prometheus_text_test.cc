#include "server/metrics/prometheus_text.h"

#include <gtest/gtest.h>

#include "server/metrics/rpc_metrics.h"

namespace xrl::server::metrics {
namespace {

TEST(PrometheusTextTest, LabelValuesAreEscaped) {
  EXPECT_EQ(EscapeLabelValue(R"(a"b\c)"
                             "\n"),
            R"(a\"b\\c\n)");
}

TEST(PrometheusTextTest, ValuesPrintShortAndExact) {
  EXPECT_EQ(FormatValue(3), "3");
  EXPECT_EQ(FormatValue(-0.5), "-0.5");
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(1.0 / 3), "0.3333333333333333");  // 16 digits read back exactly
  EXPECT_EQ(FormatValue(1.0 / 0.0), "+Inf");
  EXPECT_EQ(FormatValue(-1.0 / 0.0), "-Inf");
  EXPECT_EQ(FormatValue(0.0 / 0.0), "NaN");
}

TEST(PrometheusTextTest, FamilyAndSamples) {
  PrometheusWriter out;
  out.Family("xrl_jobs", "gauge", "Jobs.");
  out.Sample("xrl_jobs", {{"kind", "train"}, {"state", "RUNNING"}}, 2);
  out.Sample("xrl_queue_length", {}, 0);
  EXPECT_EQ(out.text(),
            "# HELP xrl_jobs Jobs.\n# TYPE xrl_jobs gauge\n"
            "xrl_jobs{kind=\"train\",state=\"RUNNING\"} 2\nxrl_queue_length 0\n");
}

TEST(PrometheusTextTest, HistogramBucketsAreCumulativeAndInclusive) {
  Histogram h({1, 2});
  for (double v : {0.5, 1.0, 1.5, 3.0}) h.Observe(v);
  PrometheusWriter out;
  h.Write("d_seconds", {{"kind", "x"}}, &out);
  EXPECT_EQ(out.text(),
            "d_seconds_bucket{kind=\"x\",le=\"1\"} 2\n"
            "d_seconds_bucket{kind=\"x\",le=\"2\"} 3\n"
            "d_seconds_bucket{kind=\"x\",le=\"+Inf\"} 4\n"
            "d_seconds_sum{kind=\"x\"} 6\n"
            "d_seconds_count{kind=\"x\"} 4\n");
}

TEST(RpcMetricsTest, CountsPerMethodAndCode) {
  RpcMetrics rpcs;
  rpcs.Record("/xrl.v1.JobService/GetJob", grpc::StatusCode::OK, 0.002);
  rpcs.Record("/xrl.v1.JobService/GetJob", grpc::StatusCode::OK, 0.004);
  rpcs.Record("/xrl.v1.JobService/GetJob", grpc::StatusCode::NOT_FOUND, 0.001);
  PrometheusWriter out;
  rpcs.Write(&out);
  EXPECT_NE(
      out.text().find("xrl_rpc_handled_total{method=\"xrl.v1.JobService/GetJob\",code=\"OK\"} 2\n"),
      std::string::npos);
  EXPECT_NE(out.text().find("xrl_rpc_handled_total{method=\"xrl.v1.JobService/GetJob\","
                            "code=\"NOT_FOUND\"} 1\n"),
            std::string::npos);
  EXPECT_NE(out.text().find("xrl_rpc_duration_seconds_bucket{method=\"xrl.v1.JobService/GetJob\","
                            "code=\"OK\",le=\"0.0025\"} 1\n"),
            std::string::npos);
}

TEST(RpcMetricsTest, MethodLabelsAreBounded) {
  RpcMetrics rpcs;
  for (int i = 0; i < RpcMetrics::kMaxMethods + 50; ++i) {
    rpcs.Record("/made.up/Method" + std::to_string(i), grpc::StatusCode::UNIMPLEMENTED, 0.001);
  }
  PrometheusWriter out;
  rpcs.Write(&out);
  EXPECT_NE(out.text().find("xrl_rpc_handled_total{method=\"other\",code=\"UNIMPLEMENTED\"} 50\n"),
            std::string::npos);
  EXPECT_EQ(out.text().find("Method" + std::to_string(RpcMetrics::kMaxMethods) + "\""),
            std::string::npos);
}

}  // namespace
}  // namespace xrl::server::metrics
