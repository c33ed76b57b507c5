// One file of a report, as BuildReport returns it.
#ifndef XRL_CORE_REPORT_REPORT_FILE_H_
#define XRL_CORE_REPORT_REPORT_FILE_H_

#include <string>

namespace xrl::report {

struct ReportFile {
  // Relative to the report's root, '/'-separated, no ".." ("figures/cartpole-v1-returns.svg").
  std::string path;
  std::string content;  // bytes
};

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_FILE_H_
