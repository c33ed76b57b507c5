#include "client/job_pages.h"

#include <set>
#include <string>

#include "absl/strings/str_cat.h"

namespace xrl::client {

absl::StatusOr<v1::ListJobsResponse> ListAllJobs(const ListPageFn& list_page,
                                                 v1::ListJobsRequest request) {
  v1::ListJobsResponse all;
  std::set<std::string> seen_tokens;
  if (!request.page_token().empty()) seen_tokens.insert(request.page_token());
  while (true) {
    absl::StatusOr<v1::ListJobsResponse> page = list_page(request);
    if (!page.ok()) return page.status();
    if (static_cast<size_t>(all.jobs_size()) + page->jobs_size() > kMaxListedJobs) {
      return absl::ResourceExhaustedError(absl::StrCat("more than ", kMaxListedJobs,
                                                       " jobs listed; filter with --kind, --state "
                                                       "or --parent"));
    }
    for (v1::Job& job : *page->mutable_jobs()) *all.add_jobs() = std::move(job);
    const std::string& token = page->next_page_token();
    if (token.empty()) return all;
    if (!seen_tokens.insert(token).second) {
      return absl::DataLossError(
          absl::StrCat("the server returned page token '", token, "' twice"));
    }
    request.set_page_token(token);
  }
}

}  // namespace xrl::client
