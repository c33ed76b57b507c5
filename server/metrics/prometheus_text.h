// Writing Prometheus' text exposition format (version 0.0.4): metric families with HELP and TYPE
// lines, samples with escaped label values, and fixed-bucket histograms.
#ifndef XRL_SERVER_METRICS_PROMETHEUS_TEXT_H_
#define XRL_SERVER_METRICS_PROMETHEUS_TEXT_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace xrl::server::metrics {

// Label names and values, in the order they are printed. Names must match
// [a-zA-Z_][a-zA-Z0-9_]* (they are ours, never a client's); values may be anything.
using Labels = std::vector<std::pair<std::string, std::string>>;

// `value` with backslash, double quote and newline escaped as the format requires.
std::string EscapeLabelValue(std::string_view value);
// A sample value: integers without exponent or fraction ("3"), others as the shortest decimal
// that reads back the same; "+Inf", "-Inf", "NaN".
std::string FormatValue(double value);

// Accumulates one exposition. Not thread-safe.
class PrometheusWriter {
 public:
  // Starts the family `name`: "# HELP name help" and "# TYPE name type" (counter, gauge,
  // histogram). Every family is started once, before its samples.
  void Family(const std::string& name, const std::string& type, const std::string& help);
  // "name{k="v",...} value".
  void Sample(const std::string& name, const Labels& labels, double value);

  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// A histogram with fixed upper bounds (ascending, +Inf implied). Not thread-safe.
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void Observe(double value);
  // The `name`_bucket (cumulative, with le), `name`_sum and `name`_count samples.
  void Write(const std::string& name, const Labels& labels, PrometheusWriter* out) const;

  int64_t count() const { return count_; }

 private:
  std::vector<double> bounds_;
  std::vector<int64_t> counts_;  // per bound, not cumulative; one more for +Inf
  double sum_ = 0.0;
  int64_t count_ = 0;
};

// Bucket bounds in seconds for RPC and HTTP latencies (1 ms .. 60 s) and for job durations
// (0.1 s .. 4 h).
const std::vector<double>& LatencyBuckets();
const std::vector<double>& JobDurationBuckets();

}  // namespace xrl::server::metrics

#endif  // XRL_SERVER_METRICS_PROMETHEUS_TEXT_H_
