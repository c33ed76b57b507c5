// RENDER, the second stage of BuildReport: draws a plan's figures with the external renderers
// (gnuplot for charts, Graphviz dot for trees) in a scratch directory.
#ifndef XRL_CORE_REPORT_RENDER_H_
#define XRL_CORE_REPORT_RENDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/report/report_file.h"
#include "core/report/report_plan.h"
#include "core/util/cancel_token.h"

namespace xrl::report {

struct ReportOptions {
  // The external renderers, looked up on PATH (Debian packages gnuplot-nox and graphviz).
  std::string gnuplot = "gnuplot";
  std::string dot = "dot";
  // Scratch space; a fresh directory is made under it and removed afterwards.
  std::string tmp_dir = "/tmp";
  // Optional; not owned, must outlive the call. Checked before each renderer run (one gnuplot
  // run, up to two dot runs; each takes well under a second for a pipeline report) and once all
  // have finished: a cancelled build returns CancelledError and no files.
  const util::CancelToken* cancel = nullptr;
};

// The pictures of `plan`, in ReportPaths order: per environment, each figure's `base`.svg and
// `base`.png, then the SVG of each tree no figure shows. FailedPreconditionError naming the
// Debian package when gnuplot or dot is missing; InternalError when a renderer fails or writes
// no picture; CancelledError as above. The scratch directory is removed however the call ends.
// Thread-safe.
absl::StatusOr<std::vector<ReportFile>> RenderFigures(const ReportPlan& plan,
                                                      const ReportOptions& options);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_RENDER_H_
