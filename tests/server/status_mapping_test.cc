#include "server/status_mapping.h"

#include <gtest/gtest.h>

#include <string>

#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

TEST(StatusMapping, KeepsCodeAndMessage) {
  const grpc::Status s = ToGrpcStatus(absl::NotFoundError("job j1 not found"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "job j1 not found");
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(ToGrpcStatus(absl::Status(static_cast<absl::StatusCode>(99), "x")).error_code(),
            grpc::StatusCode::UNKNOWN);
}

// Issue 15: a message grown with hostile input reached the client as RESOURCE_EXHAUSTED
// ("metadata size exceeds limit") instead of its own code.
TEST(StatusMapping, BoundsHugeMessages) {
  const std::string huge = absl::StrCat("activation: got '", std::string(4 << 20, 'a'), "'");
  const grpc::Status s = ToGrpcStatus(absl::InvalidArgumentError(huge));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_LT(s.error_message().size(), 2200u);
  EXPECT_EQ(s.error_message().substr(0, 17), "activation: got '");
  EXPECT_NE(s.error_message().find("(message of 4194322 bytes truncated)"), std::string::npos);
}

}  // namespace
}  // namespace xrl::server
