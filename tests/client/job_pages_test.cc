#include "client/job_pages.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace xrl::client {
namespace {

// Serves `total` jobs "j0".."j<total-1>" in pages of the request's page_size (default 2); the
// token is the next job's index. Records every request.
class FakeLister {
 public:
  explicit FakeLister(int total) : total_(total) {}

  absl::StatusOr<v1::ListJobsResponse> operator()(const v1::ListJobsRequest& request) {
    requests_.push_back(request);
    if (fail_on_call_ == static_cast<int>(requests_.size())) {
      return absl::UnavailableError("server went away");
    }
    const int start = request.page_token().empty() ? 0 : std::stoi(request.page_token());
    const int size = request.page_size() > 0 ? request.page_size() : 2;
    v1::ListJobsResponse page;
    for (int i = start; i < std::min(total_, start + size); ++i) {
      page.add_jobs()->set_id(absl::StrCat("j", i));
    }
    if (start + size < total_) page.set_next_page_token(absl::StrCat(start + size));
    if (repeat_token_) page.set_next_page_token("2");  // the second page points at itself
    return page;
  }

  const std::vector<v1::ListJobsRequest>& requests() const { return requests_; }
  void FailOnCall(int n) { fail_on_call_ = n; }
  void RepeatToken() { repeat_token_ = true; }

 private:
  int total_;
  int fail_on_call_ = 0;
  bool repeat_token_ = false;
  std::vector<v1::ListJobsRequest> requests_;
};

ListPageFn Fn(FakeLister& lister) {
  return [&lister](const v1::ListJobsRequest& r) { return lister(r); };
}

TEST(ListAllJobsTest, FollowsEveryPageInOrderKeepingTheFilters) {
  FakeLister lister(5);
  v1::ListJobsRequest request;
  request.set_kind("distill");
  request.set_view(v1::JOB_VIEW_FULL);
  absl::StatusOr<v1::ListJobsResponse> all = ListAllJobs(Fn(lister), request);
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->jobs_size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(all->jobs(i).id(), absl::StrCat("j", i));
  EXPECT_EQ(all->next_page_token(), "");
  ASSERT_EQ(lister.requests().size(), 3u);
  EXPECT_EQ(lister.requests()[0].page_token(), "");
  EXPECT_EQ(lister.requests()[1].page_token(), "2");
  EXPECT_EQ(lister.requests()[2].page_token(), "4");
  for (const v1::ListJobsRequest& r : lister.requests()) {
    EXPECT_EQ(r.kind(), "distill");
    EXPECT_EQ(r.view(), v1::JOB_VIEW_FULL);
  }
}

TEST(ListAllJobsTest, OnePageNeedsOneCall) {
  FakeLister lister(3);
  v1::ListJobsRequest request;
  request.set_page_size(100);
  absl::StatusOr<v1::ListJobsResponse> all = ListAllJobs(Fn(lister), request);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->jobs_size(), 3);
  EXPECT_EQ(lister.requests().size(), 1u);
}

TEST(ListAllJobsTest, AnEmptyStoreListsNothing) {
  FakeLister lister(0);
  absl::StatusOr<v1::ListJobsResponse> all = ListAllJobs(Fn(lister), {});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->jobs_size(), 0);
}

TEST(ListAllJobsTest, AFailedPageFailsTheListing) {
  FakeLister lister(9);
  lister.FailOnCall(2);
  EXPECT_EQ(ListAllJobs(Fn(lister), {}).status().code(), absl::StatusCode::kUnavailable);
}

TEST(ListAllJobsTest, ARepeatedTokenIsDataLossNotALoop) {
  FakeLister lister(9);
  lister.RepeatToken();
  EXPECT_EQ(ListAllJobs(Fn(lister), {}).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(lister.requests().size(), 2u);
}

}  // namespace
}  // namespace xrl::client
