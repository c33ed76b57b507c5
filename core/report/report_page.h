// PAGE, the last stage of BuildReport: the self-contained index.html (figures inline as SVG data
// URIs, tables, every tree's rules). Pure.
#ifndef XRL_CORE_REPORT_REPORT_PAGE_H_
#define XRL_CORE_REPORT_REPORT_PAGE_H_

#include <map>
#include <string>

#include "core/report/report_input.h"
#include "core/report/report_plan.h"

namespace xrl::report {

// index.html. Preconditions: `plan` is PlanReport(input); `svgs` maps each figure's
// `base`.svg path to its SVG bytes (RenderFigures' output) for every figure of the plan.
std::string ReportPage(const ReportInput& input, const ReportPlan& plan,
                       const std::map<std::string, std::string>& svgs);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_PAGE_H_
