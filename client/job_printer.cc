#include "client/job_printer.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/agent_table.h"
#include "client/command_error.h"
#include "client/enum_names.h"
#include "client/job_fields.h"
#include "client/proto_json.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

std::string Percent(double fraction) { return absl::StrFormat("%.0f%%", 100 * fraction); }

}  // namespace

void PrintMessageJson(const google::protobuf::Message& message, std::ostream& out) {
  absl::StatusOr<std::string> json = MessageToJson(message);
  ThrowIfError(json.status(), "-o json");
  out << *json << "\n";
}

void PrintJob(const v1::Job& job, const GlobalOptions& global, std::ostream& out) {
  if (global.output == "json") {
    PrintMessageJson(job, out);
    return;
  }
  TablePrinter table({"FIELD", "VALUE"});
  table.AddRow({"id", job.id()});
  table.AddRow({"kind", job.kind()});
  if (!job.parent().empty()) table.AddRow({"parent", job.parent()});
  table.AddRow({"state", StateName(job.state())});
  table.AddRow({"progress", Percent(job.progress())});
  for (const auto& [name, value] : SpecRows(job.spec())) table.AddRow({"spec." + name, value});
  if (!job.done()) {
    for (const auto& [name, value] : MetricsRows(job.metrics())) {
      table.AddRow({"metrics." + name, value});
    }
  }
  if (job.has_response()) {
    for (const auto& [name, value] : ResultRows(job.response())) {
      table.AddRow({"result." + name, value});
    }
  } else if (job.state() == v1::SUCCEEDED) {
    table.AddRow({"result", "(not in this view: --view full)"});
  }
  if (job.has_error()) table.AddRow({"error", job.error().message()});
  table.Print(out);
  if (job.response().has_pipeline()) {
    out << "\n";
    PrintAgentTable(AgentsOf(job.response().pipeline()), out);
  }
}

std::string CreatedCell(int64_t epoch_ms, bool utc) {
  if (epoch_ms <= 0) return "-";
  return absl::FormatTime("%Y-%m-%d %H:%M:%S", absl::FromUnixMillis(epoch_ms),
                          utc ? absl::UTCTimeZone() : absl::LocalTimeZone());
}

std::string DurationCell(const v1::Job& job, int64_t now_ms) {
  if (job.start_time_ms() <= 0) return "-";
  const int64_t end = job.end_time_ms() > 0 ? job.end_time_ms() : now_ms;
  const double seconds = std::max<int64_t>(0, end - job.start_time_ms()) / 1000.0;
  if (seconds < 60) return absl::StrFormat("%.1fs", seconds);
  const int64_t s = static_cast<int64_t>(seconds);
  if (s < 3600) return absl::StrFormat("%dm%02ds", s / 60, s % 60);
  return absl::StrFormat("%dh%02dm", s / 3600, (s % 3600) / 60);
}

void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global, std::ostream& out,
                  int64_t now_ms) {
  if (global.output == "json") {
    PrintMessageJson(list, out);
    return;
  }
  TablePrinter table({"ID", "KIND", "STATE", "PROGRESS", "ENV", "CREATED", "DURATION", "PARENT"});
  for (const v1::Job& job : list.jobs()) {
    table.AddRow({job.id(), job.kind(), StateName(job.state()), Percent(job.progress()),
                  SpecEnv(job.spec()), CreatedCell(job.create_time_ms()), DurationCell(job, now_ms),
                  job.parent()});
  }
  table.Print(out);
}

void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global,
                  std::ostream& out) {
  PrintJobList(list, global, out, absl::ToUnixMillis(absl::Now()));
}

std::string ProgressLine(const v1::Job& job) {
  std::string line = absl::StrFormat("%s %s %s %4s", job.id(), job.kind(), StateName(job.state()),
                                     Percent(job.progress()));
  for (const auto& [name, value] : MetricsRows(job.metrics())) {
    absl::StrAppend(&line, " ", name, "=", value);
  }
  if (job.has_error()) absl::StrAppend(&line, " error: ", job.error().message());
  return line;
}

ProgressReporter::ProgressReporter()
    : ProgressReporter(::isatty(STDERR_FILENO) == 1, std::cerr,
                       [] { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); }) {}

ProgressReporter::ProgressReporter(bool terminal, std::ostream& out, std::function<double()> now)
    : terminal_(terminal), out_(out), now_(std::move(now)) {}

ProgressReporter::~ProgressReporter() {
  if (terminal_ && drawn_) out_ << "\n";
}

void ProgressReporter::Update(const v1::Job& job) {
  if (!terminal_) {
    const double now = now_();
    if (logged_any_ && job.state() == last_state_ && now - last_line_at_ < kLogIntervalSeconds) {
      return;
    }
    out_ << ProgressLine(job) << std::endl;
    logged_any_ = true;
    last_state_ = job.state();
    last_line_at_ = now;
    return;
  }
  constexpr int kWidth = 30;
  // The server's fraction is not trusted to be in 0..1.
  const int filled = std::clamp(static_cast<int>(job.progress() * kWidth + 0.5), 0, kWidth);
  std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
  std::string line = ProgressLine(job);
  if (line.size() > 90) line = line.substr(0, 90);
  out_ << "\r[" << bar << "] " << line << "\x1b[K" << std::flush;
  drawn_ = true;
}

}  // namespace xrl::client
