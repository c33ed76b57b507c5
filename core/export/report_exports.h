// The report bundle's deployable students: every tree agent and the logistic regression of a
// pipeline's results as ONNX and C files beside their rules.
#ifndef XRL_CORE_EXPORT_REPORT_EXPORTS_H_
#define XRL_CORE_EXPORT_REPORT_EXPORTS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/report/report_file.h"
#include "core/report/report_input.h"

namespace xrl::exports {

// Per environment in input order, per agent in EnvResults::agents order (each agent with a tree
// in EnvResults::trees, and "logreg" when EnvResults::logreg is set): "rules/<slug>-<agent>.onnx"
// then "rules/<slug>-<agent>.c" (slug report::EnvSlug; the C function
// xrl_policy_<CName(slug_agent)>, e.g. xrl_policy_cartpole_v1_tree_d3). Errors as ExportStudent,
// with the file's path in front. Deterministic; thread-safe.
absl::StatusOr<std::vector<report::ReportFile>> StudentExportFiles(
    const report::ReportInput& input);

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_REPORT_EXPORTS_H_
