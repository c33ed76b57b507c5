#include "core/export/report_exports.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/export/c_export.h"
#include "core/export/student_export.h"
#include "core/report/report_plan.h"

namespace xrl::exports {
namespace {

absl::Status AddExports(const rl::Policy& student, const std::string& slug,
                        const std::string& agent, std::vector<report::ReportFile>* files) {
  for (ExportFormat format : {ExportFormat::kOnnx, ExportFormat::kC}) {
    const std::string path = absl::StrCat("rules/", slug, "-", agent, FileExtension(format));
    absl::StatusOr<std::string> bytes =
        ExportStudent(student, format, CName(absl::StrCat(slug, "_", agent)));
    if (!bytes.ok()) {
      return absl::Status(bytes.status().code(),
                          absl::StrCat(path, ": ", bytes.status().message()));
    }
    files->push_back({path, *std::move(bytes)});
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::vector<report::ReportFile>> StudentExportFiles(
    const report::ReportInput& input) {
  std::vector<report::ReportFile> files;
  for (const report::EnvResults& e : input.envs) {
    const std::string slug = report::EnvSlug(e.env_id);
    for (const report::AgentResult& agent : e.agents) {
      auto tree = e.trees.find(agent.name);
      if (tree != e.trees.end()) {
        if (absl::Status s = AddExports(tree->second, slug, agent.name, &files); !s.ok()) return s;
      } else if (agent.name == "logreg" && e.logreg.has_value()) {
        if (absl::Status s = AddExports(*e.logreg, slug, agent.name, &files); !s.ok()) return s;
      }
    }
  }
  return files;
}

}  // namespace xrl::exports
