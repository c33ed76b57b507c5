#include "client/job_printer.h"

#include <unistd.h>

#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/table_printer.h"

namespace xrl::client {
namespace {

nlohmann::json ParseOrString(const std::string& text) {
  if (text.empty()) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? nlohmann::json(text) : j;
}

std::string Brief(const nlohmann::json& v) {
  if (v.is_number_float()) return absl::StrFormat("%.4g", v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  const std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

}  // namespace

const char* StateName(v1::JobState state) {
  switch (state) {
    case v1::QUEUED:
      return "QUEUED";
    case v1::RUNNING:
      return "RUNNING";
    case v1::SUCCEEDED:
      return "SUCCEEDED";
    case v1::FAILED:
      return "FAILED";
    case v1::CANCELLED:
      return "CANCELLED";
    default:
      return "UNSPECIFIED";
  }
}

nlohmann::json JobToJson(const v1::Job& job) {
  nlohmann::json j = {{"id", job.id()},
                      {"kind", job.kind()},
                      {"parent", job.parent()},
                      {"state", StateName(job.state())},
                      {"done", job.done()},
                      {"progress", job.progress()},
                      {"spec", ParseOrString(job.spec_json())},
                      {"metrics", ParseOrString(job.metrics_json())},
                      {"create_time_ms", job.create_time_ms()},
                      {"start_time_ms", job.start_time_ms()},
                      {"end_time_ms", job.end_time_ms()}};
  if (job.has_response_json()) j["result"] = ParseOrString(job.response_json());
  if (job.has_error()) {
    j["error"] = {{"code", job.error().code()}, {"message", job.error().message()}};
  }
  return j;
}

void PrintJob(const v1::Job& job, const GlobalOptions& global, std::ostream& out) {
  const nlohmann::json j = JobToJson(job);
  if (global.output == "json") {
    out << j.dump() << "\n";
    return;
  }
  TablePrinter table({"FIELD", "VALUE"});
  table.AddRow({"id", job.id()});
  table.AddRow({"kind", job.kind()});
  if (!job.parent().empty()) table.AddRow({"parent", job.parent()});
  table.AddRow({"state", StateName(job.state())});
  table.AddRow({"progress", absl::StrFormat("%.0f%%", 100 * job.progress())});
  for (const auto& [key, value] : j["spec"].items()) table.AddRow({"spec." + key, Brief(value)});
  if (j.contains("result")) {
    for (const auto& [key, value] : j["result"].items()) {
      if (key == "curve" || key == "rules" || key == "lengths" || key == "results" ||
          key == "files" || key == "returns") {
        continue;  // see -o json
      }
      table.AddRow({"result." + key, Brief(value)});
    }
  }
  if (job.has_error()) table.AddRow({"error", job.error().message()});
  table.Print(out);
}

void PrintJobs(const std::vector<v1::Job>& jobs, const GlobalOptions& global, std::ostream& out) {
  if (global.output == "json") {
    nlohmann::json all = nlohmann::json::array();
    for (const v1::Job& job : jobs) all.push_back(JobToJson(job));
    out << all.dump() << "\n";
    return;
  }
  TablePrinter table({"ID", "KIND", "STATE", "PROGRESS", "ENV", "PARENT"});
  for (const v1::Job& job : jobs) {
    const nlohmann::json spec = ParseOrString(job.spec_json());
    table.AddRow({job.id(), job.kind(), StateName(job.state()),
                  absl::StrFormat("%.0f%%", 100 * job.progress()),
                  spec.is_object() ? spec.value("env_id", "") : "", job.parent()});
  }
  table.Print(out);
}

std::string ProgressLine(const v1::Job& job) {
  std::string line = absl::StrFormat("%s %s %s %3.0f%%", job.id(), job.kind(),
                                     StateName(job.state()), 100 * job.progress());
  const nlohmann::json metrics = ParseOrString(job.metrics_json());
  if (metrics.is_object()) {
    for (const auto& [key, value] : metrics.items())
      absl::StrAppend(&line, " ", key, "=", Brief(value));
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
  const int filled = static_cast<int>(job.progress() * kWidth + 0.5);
  std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
  std::string line = ProgressLine(job);
  if (line.size() > 90) line = line.substr(0, 90);
  std::cerr << "\r[" << bar << "] " << line << "\x1b[K" << std::flush;
  drawn_ = true;
}

}  // namespace xrl::client
