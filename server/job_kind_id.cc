#include "server/job_kind_id.h"

#include <array>
#include <utility>

#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

// The one name table. Invariant: in JobKindId's order, every value once; the names are what the
// stores have always written, so existing databases read unchanged.
constexpr std::array<std::pair<JobKindId, const char*>, 7> kNames = {{
    {JobKindId::kTrain, "train"},
    {JobKindId::kCollect, "collect"},
    {JobKindId::kDistill, "distill"},
    {JobKindId::kEvaluate, "evaluate"},
    {JobKindId::kPipeline, "pipeline"},
    {JobKindId::kUpload, "upload"},
    {JobKindId::kImport, "import"},
}};

}  // namespace

const std::string& JobKindName(JobKindId kind) {
  static const std::array<std::string, kNames.size()>* const names = [] {
    auto* out = new std::array<std::string, kNames.size()>;
    for (size_t i = 0; i < kNames.size(); ++i) (*out)[i] = kNames[i].second;
    return out;
  }();
  return (*names)[static_cast<size_t>(kind)];
}

std::optional<JobKindId> FindJobKind(const std::string& name) {
  for (const auto& [id, n] : kNames) {
    if (n == name) return id;
  }
  return std::nullopt;
}

absl::StatusOr<JobKindId> ParseJobKind(const std::string& field, const std::string& name) {
  if (std::optional<JobKindId> kind = FindJobKind(name)) return *kind;
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": '", name.substr(0, 64), "' is not one of: ", JobKindNameList()));
}

std::optional<JobKindId> JobKindOf(const v1::JobSpec& spec) {
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain:
      return JobKindId::kTrain;
    case v1::JobSpec::kCollect:
      return JobKindId::kCollect;
    case v1::JobSpec::kDistill:
      return JobKindId::kDistill;
    case v1::JobSpec::kEvaluate:
      return JobKindId::kEvaluate;
    case v1::JobSpec::kPipeline:
      return JobKindId::kPipeline;
    case v1::JobSpec::kUpload:
      return JobKindId::kUpload;
    case v1::JobSpec::kTeacherImport:
      return JobKindId::kImport;
    case v1::JobSpec::KIND_NOT_SET:
      break;
  }
  return std::nullopt;
}

const std::string& JobKindNameList() {
  static const std::string* const list = [] {
    auto* out = new std::string;
    for (const auto& [id, name] : kNames) absl::StrAppend(out, out->empty() ? "" : ", ", name);
    return out;
  }();
  return *list;
}

std::ostream& operator<<(std::ostream& out, JobKindId kind) { return out << JobKindName(kind); }

}  // namespace xrl::server
