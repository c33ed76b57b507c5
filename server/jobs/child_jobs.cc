#include "server/jobs/child_jobs.h"

#include <google/protobuf/util/message_differencer.h>

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/jobs/common.h"

namespace xrl::server::jobs {

using google::protobuf::util::MessageDifferencer;

absl::Status ChildJobs::LoadPrevious() {
  JobFilter filter;
  filter.parent = parent_.id;
  filter.full = true;
  filter.limit = 1000;
  do {
    absl::StatusOr<JobPage> page = jobs_->List(filter);
    if (!page.ok()) return page.status();
    for (JobRecord& j : page->jobs) previous_.push_back(std::move(j));
    filter.after_sequence = page->next_after;
  } while (filter.after_sequence != 0);
  return absl::OkStatus();
}

absl::Status ChildJobs::Ensure(const std::string& role, const std::string& kind,
                               const v1::JobSpec& spec) {
  if (children_.contains(role)) return absl::OkStatus();
  absl::StatusOr<ValidatedSpec> validated = jobs_->Validate(spec);
  if (!validated.ok()) return Prefixed(role, validated.status());
  Child child{kind, "", {}};
  for (const JobRecord& p : previous_) {
    if (JobKindName(p.kind) == kind && p.state != v1::FAILED && p.state != v1::CANCELLED &&
        MessageDifferencer::Equals(p.spec, validated->spec)) {
      child.id = p.id;
      child.last = p;
    }
  }
  if (child.id.empty()) {
    absl::StatusOr<JobRecord> submitted = jobs_->SubmitValidated(*validated, parent_.id);
    if (!submitted.ok()) return Prefixed(role, submitted.status());
    child.id = submitted->id;
    child.last = *submitted;
  }
  children_[role] = std::move(child);
  return absl::OkStatus();
}

absl::Status ChildJobs::Refresh() {
  for (auto& [role, child] : children_) {
    if (child.last.done()) continue;
    absl::StatusOr<JobRecord> now = jobs_->Get(child.id, /*full=*/true);
    if (!now.ok()) {
      return absl::AbortedError(
          absl::StrCat("child job ", child.id, " (", role, ") is gone: ", now.status().message()));
    }
    child.last = *std::move(now);
    if (child.last.state == v1::FAILED || child.last.state == v1::CANCELLED) {
      return absl::AbortedError(absl::StrCat("child job ", child.id, " (", role, ") ",
                                             JobStateName(child.last.state), ": ",
                                             child.last.error));
    }
    // Result cases are numbered as the spec's, so a succeeded child carries its kind's result.
    if (child.last.state == v1::SUCCEEDED && static_cast<int>(child.last.result.kind_case()) !=
                                                 static_cast<int>(child.last.spec.kind_case())) {
      return absl::InternalError(
          absl::StrCat("child job ", child.id, " (", role, ") succeeded without its result"));
    }
  }
  return absl::OkStatus();
}

const JobRecord* ChildJobs::Succeeded(const std::string& role) const {
  auto it = children_.find(role);
  if (it == children_.end() || it->second.last.state != v1::SUCCEEDED) return nullptr;
  return &it->second.last;
}

int ChildJobs::succeeded() const {
  int n = 0;
  for (const auto& [role, child] : children_) n += child.last.state == v1::SUCCEEDED;
  return n;
}

void ChildJobs::CancelUnfinished() {
  for (auto& [role, child] : children_) {
    if (!child.last.done()) (void)jobs_->Cancel(child.id);
  }
}

void ChildJobs::AddTo(google::protobuf::RepeatedPtrField<v1::PipelineChild>* out) const {
  for (const auto& [role, child] : children_) {
    v1::PipelineChild* c = out->Add();
    c->set_id(child.id);
    c->set_role(role);
    c->set_kind(child.kind);
    c->set_state(child.last.state);
  }
}

}  // namespace xrl::server::jobs
