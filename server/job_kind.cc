#include "server/job_kind.h"

namespace xrl::server {

std::string KindName(const v1::JobSpec& spec) {
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain:
      return "train";
    case v1::JobSpec::kCollect:
      return "collect";
    case v1::JobSpec::kDistill:
      return "distill";
    case v1::JobSpec::kEvaluate:
      return "evaluate";
    case v1::JobSpec::kPipeline:
      return "pipeline";
    case v1::JobSpec::kUpload:
      return "upload";
    case v1::JobSpec::kTeacherImport:
      return "import";
    case v1::JobSpec::KIND_NOT_SET:
      break;
  }
  return "";
}

}  // namespace xrl::server
