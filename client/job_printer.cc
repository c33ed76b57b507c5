#include "client/job_printer.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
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

void PrintJobList(const v1::ListJobsResponse& list, const GlobalOptions& global,
                  std::ostream& out) {
  if (global.output == "json") {
    PrintMessageJson(list, out);
    return;
  }
  TablePrinter table({"ID", "KIND", "STATE", "PROGRESS", "ENV", "PARENT"});
  for (const v1::Job& job : list.jobs()) {
    table.AddRow({job.id(), job.kind(), StateName(job.state()), Percent(job.progress()),
                  SpecEnv(job.spec()), job.parent()});
  }
  table.Print(out);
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

ProgressReporter::ProgressReporter() : terminal_(::isatty(STDERR_FILENO) == 1) {}

ProgressReporter::~ProgressReporter() {
  if (terminal_ && drawn_) std::cerr << "\n";
}

void ProgressReporter::Update(const v1::Job& job) {
  if (!terminal_) {
    std::cerr << ProgressLine(job) << "\n";
    return;
  }
  constexpr int kWidth = 30;
  // The server's fraction is not trusted to be in 0..1.
  const int filled = std::clamp(static_cast<int>(job.progress() * kWidth + 0.5), 0, kWidth);
  std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
  std::string line = ProgressLine(job);
  if (line.size() > 90) line = line.substr(0, 90);
  std::cerr << "\r[" << bar << "] " << line << "\x1b[K" << std::flush;
  drawn_ = true;
}

}  // namespace xrl::client
