// Turns pipeline results into the report: figures (SVG + PNG), results.json / results.csv, every
// tree's rules as JSON and text, and one self-contained index.html that shows all of it.
#ifndef XRL_CORE_REPORT_REPORT_BUILDER_H_
#define XRL_CORE_REPORT_REPORT_BUILDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/report/report_input.h"

namespace xrl::report {

struct ReportOptions {
  // The external renderers, looked up on PATH (Debian packages gnuplot-nox and graphviz).
  std::string gnuplot = "gnuplot";
  std::string dot = "dot";
  // Scratch space; a fresh directory is made under it and removed afterwards.
  std::string tmp_dir = "/tmp";
};

// One file of the report; `path` is relative ("figures/cartpole-v1-returns.svg").
struct ReportFile {
  std::string path;
  std::string content;  // bytes
};

// The report's files, index.html first. FailedPreconditionError when gnuplot or dot is missing;
// InvalidArgumentError for an unknown environment or malformed tree rules. Thread-safe.
absl::StatusOr<std::vector<ReportFile>> BuildReport(const ReportInput& input,
                                                    const ReportOptions& options = {});

// "CartPole-v1" -> "cartpole-v1": the prefix of an environment's report files.
std::string EnvSlug(const std::string& env_id);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_BUILDER_H_
