#include "server/session_manager.h"

#include <gtest/gtest.h>

#include "core/envs/registry.h"

namespace xrl::server {
namespace {

using Clock = std::chrono::steady_clock;

class SessionManagerTest : public ::testing::Test {
 protected:
  SessionManager Make(int max_sessions, int idle_seconds) {
    SessionManagerOptions options;
    options.max_sessions = max_sessions;
    options.idle_timeout = std::chrono::seconds(idle_seconds);
    return SessionManager(options, [this] { return now_; });
  }
  std::unique_ptr<envs::Env> Env() { return *envs::MakeEnv("CartPole-v1"); }

  Clock::time_point now_{};
};

TEST_F(SessionManagerTest, CapIsEnforcedAndClosingFreesASlot) {
  SessionManager sessions = Make(2, 60);
  auto a = sessions.Create(Env());
  auto b = sessions.Create(Env());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(*a, *b);
  auto c = sessions.Create(Env());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(c.status().message().find("limit 2"), std::string::npos);
  ASSERT_TRUE(sessions.Close(*a).ok());
  EXPECT_TRUE(sessions.Create(Env()).ok());
}

TEST_F(SessionManagerTest, IdleSessionsExpireAndUseKeepsThemAlive) {
  SessionManager sessions = Make(2, 10);
  const std::string id = *sessions.Create(Env());
  const std::string other = *sessions.Create(Env());
  auto touch = [](envs::Env&) { return absl::OkStatus(); };
  now_ += std::chrono::seconds(8);
  ASSERT_TRUE(sessions.WithSession(id, touch).ok());
  now_ += std::chrono::seconds(8);  // `other` idle 16 s, `id` 8 s
  EXPECT_TRUE(sessions.WithSession(id, touch).ok());
  EXPECT_EQ(sessions.WithSession(other, touch).code(), absl::StatusCode::kNotFound);
  // The expired slot is free again.
  EXPECT_TRUE(sessions.Create(Env()).ok());
  now_ += std::chrono::seconds(11);
  EXPECT_TRUE(sessions.Create(Env()).ok());  // sweeps both idle sessions first
  EXPECT_EQ(sessions.size(), 1);
}

TEST_F(SessionManagerTest, MalformedAndUnknownIds) {
  SessionManager sessions = Make(4, 60);
  auto noop = [](envs::Env&) { return absl::OkStatus(); };
  EXPECT_EQ(sessions.WithSession("../../etc/passwd", noop).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(sessions.WithSession(std::string(32, 'a'), noop).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(sessions.Close("").code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(SessionManagerTest, FunctionStatusIsReturned) {
  SessionManager sessions = Make(4, 60);
  const std::string id = *sessions.Create(Env());
  const absl::Status s = sessions.WithSession(
      id, [](envs::Env&) { return absl::InvalidArgumentError("action: bad"); });
  EXPECT_EQ(s.message(), "action: bad");
}

TEST(SessionManagerOptionsTest, ValidateNamesFieldAndRange) {
  SessionManagerOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.max_sessions = 0;
  EXPECT_NE(options.Validate().message().find("max_sessions"), std::string::npos);
  options.max_sessions = 5;
  options.idle_timeout = std::chrono::seconds(0);
  EXPECT_NE(options.Validate().message().find(">= 1 s"), std::string::npos);
}

}  // namespace
}  // namespace xrl::server
