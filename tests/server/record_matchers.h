// Equality checks of the job layer's tests: protobuf messages field by field, and job records
// field by field (what a store must give back exactly as it was written).
#ifndef XRL_TESTS_SERVER_RECORD_MATCHERS_H_
#define XRL_TESTS_SERVER_RECORD_MATCHERS_H_

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "server/job.h"

namespace xrl::server::testing {

// Success when the two messages are equal field by field; else both, as text.
inline ::testing::AssertionResult ProtoEquals(const google::protobuf::Message& a,
                                              const google::protobuf::Message& b) {
  if (google::protobuf::util::MessageDifferencer::Equals(a, b)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "\n"
                                       << a.DebugString() << "differs from\n"
                                       << b.DebugString();
}

// Every field of two records.
inline void ExpectSameRecord(const JobRecord& a, const JobRecord& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.parent, b.parent);
  EXPECT_TRUE(ProtoEquals(a.spec, b.spec));
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.progress, b.progress);
  EXPECT_TRUE(ProtoEquals(a.metrics, b.metrics));
  EXPECT_TRUE(ProtoEquals(a.result, b.result));
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.error_code, b.error_code);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.create_time_ms, b.create_time_ms);
  EXPECT_EQ(a.start_time_ms, b.start_time_ms);
  EXPECT_EQ(a.end_time_ms, b.end_time_ms);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.lease_epoch, b.lease_epoch);
}

}  // namespace xrl::server::testing

#endif  // XRL_TESTS_SERVER_RECORD_MATCHERS_H_
