// Following ListJobs' next_page_token to the end, independent of the transport.
#ifndef XRL_CLIENT_JOB_PAGES_H_
#define XRL_CLIENT_JOB_PAGES_H_

#include <cstddef>
#include <functional>

#include "absl/status/statusor.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// Fetches one page (JobClient::List, or a fake).
using ListPageFn = std::function<absl::StatusOr<v1::ListJobsResponse>(const v1::ListJobsRequest&)>;

// Most jobs one listing collects (about the server's whole store many times over).
inline constexpr size_t kMaxListedJobs = 1000000;

// Calls `list_page` with `request`, then with each next_page_token in turn, until a page has
// none; returns every page's jobs in order, with an empty next_page_token. A page's error is
// returned as is. DataLossError if the server hands out a token twice (it would loop forever);
// ResourceExhaustedError past kMaxListedJobs jobs.
absl::StatusOr<v1::ListJobsResponse> ListAllJobs(const ListPageFn& list_page,
                                                 v1::ListJobsRequest request);

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_PAGES_H_
