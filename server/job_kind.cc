#include "server/job_kind.h"

#include <algorithm>
#include <vector>

#include "absl/strings/str_join.h"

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

namespace {

// KindName of every spec case, in JobSpec's order.
const std::vector<std::string>& AllKindNames() {
  static const std::vector<std::string>* const names = [] {
    auto* out = new std::vector<std::string>;
    const google::protobuf::OneofDescriptor* kinds =
        v1::JobSpec::descriptor()->FindOneofByName("kind");
    for (int i = 0; i < kinds->field_count(); ++i) {
      v1::JobSpec spec;
      spec.GetReflection()->MutableMessage(&spec, kinds->field(i));
      if (std::string name = KindName(spec); !name.empty()) out->push_back(std::move(name));
    }
    return out;
  }();
  return *names;
}

}  // namespace

bool IsKindName(const std::string& name) {
  const std::vector<std::string>& names = AllKindNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

const std::string& KindNameList() {
  static const std::string* const list = new std::string(absl::StrJoin(AllKindNames(), ", "));
  return *list;
}

}  // namespace xrl::server
