// Turns pipeline results into the report: figures (SVG + PNG), results.json / results.csv, every
// tree's rules as JSON and text, and one self-contained index.html that shows all of it.
//
// Three stages, each usable on its own: PlanReport (report_plan.h: what to draw, captions, paths;
// pure), RenderFigures (render.h: gnuplot and dot in a scratch directory) and ReportPage
// (report_page.h: the HTML).
#ifndef XRL_CORE_REPORT_REPORT_BUILDER_H_
#define XRL_CORE_REPORT_REPORT_BUILDER_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/report/render.h"
#include "core/report/report_file.h"
#include "core/report/report_input.h"
#include "core/report/report_plan.h"

namespace xrl::report {

// The report's files in ReportPaths order (index.html first, then the gnuplot / DOT sources and
// rules, the pictures, results.json and results.csv). InvalidArgumentError for input PlanReport
// refuses (an unknown environment, a malformed tree, ...); FailedPreconditionError naming the
// Debian package when gnuplot or dot is missing; CancelledError when options.cancel is set before
// or during rendering. Never throws. Thread-safe.
absl::StatusOr<std::vector<ReportFile>> BuildReport(const ReportInput& input,
                                                    const ReportOptions& options = {});

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_BUILDER_H_
