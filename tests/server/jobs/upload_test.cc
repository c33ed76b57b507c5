// Upload jobs (server/jobs/upload.cc): created by ArtifactService.UploadDataset, never submitted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectRefused;
using ::testing::HasSubstr;
using UploadJobTest = testing::JobKindsTest;

TEST_F(UploadJobTest, UploadsCannotBeSubmitted) {
  v1::JobSpec upload;
  upload.mutable_upload()->set_env_id("CartPole-v1");
  ExpectRefused(manager().Submit(upload).status(), absl::StatusCode::kInvalidArgument, {"upload"});
  ExpectRefused(manager().Submit(v1::JobSpec()).status(), absl::StatusCode::kInvalidArgument,
                {"spec"});
}

}  // namespace
}  // namespace xrl::server
