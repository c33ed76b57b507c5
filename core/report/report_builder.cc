#include "core/report/report_builder.h"

#include <exception>
#include <map>

#include "absl/strings/str_cat.h"
#include "core/report/report_page.h"

namespace xrl::report {
namespace {

absl::StatusOr<std::vector<ReportFile>> Build(const ReportInput& input,
                                              const ReportOptions& options) {
  if (options.cancel != nullptr && options.cancel->cancelled()) {
    return absl::CancelledError("report build cancelled");
  }
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  if (!plan.ok()) return plan.status();
  absl::StatusOr<std::vector<ReportFile>> pictures = RenderFigures(*plan, options);
  if (!pictures.ok()) return pictures.status();
  std::map<std::string, std::string> svgs;
  for (const ReportFile& p : *pictures) {
    if (p.path.ends_with(".svg")) svgs[p.path] = p.content;
  }
  std::vector<ReportFile> files = {{"index.html", ReportPage(input, *plan, svgs)}};
  for (ReportFile& f : SourceFiles(*plan)) files.push_back(std::move(f));
  for (ReportFile& f : *pictures) files.push_back(std::move(f));
  files.push_back(std::move(plan->results_json));
  files.push_back(std::move(plan->results_csv));
  return files;
}

}  // namespace

absl::StatusOr<std::vector<ReportFile>> BuildReport(const ReportInput& input,
                                                    const ReportOptions& options) {
  // The edge of the report module: nothing below is expected to throw (JSON dumps are caught where
  // they happen), but an exception from the standard library (bad_alloc, thread creation) must
  // not cross into the caller's StatusOr API.
  try {
    return Build(input, options);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("building the report: ", e.what()));
  }
}

}  // namespace xrl::report
