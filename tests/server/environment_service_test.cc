// The environment service over a real gRPC channel to an in-process server on an ephemeral port.
#include "server/environment_service.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "client/env_client.h"
#include "core/envs/registry.h"
#include "server/status_mapping.h"

namespace xrl::server {
namespace {

class EnvironmentServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SessionManagerOptions options;
    options.max_sessions = 3;
    sessions_ = std::make_unique<SessionManager>(options);
    service_ = std::make_unique<EnvironmentServiceImpl>(sessions_.get(), &auth_);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(port, 0);
    const std::string address = "127.0.0.1:" + std::to_string(port);
    client_ = std::make_unique<client::EnvClient>(
        grpc::CreateChannel(address, grpc::InsecureChannelCredentials()), address, 10);
  }
  void TearDown() override { server_->Shutdown(); }

  TokenAuth auth_;  // disabled
  std::unique_ptr<SessionManager> sessions_;
  std::unique_ptr<EnvironmentServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<client::EnvClient> client_;
};

TEST_F(EnvironmentServiceTest, ListsSpecsWithNames) {
  auto list = client_->ListEnvironments();
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->environments_size(), 3);
  const auto& acrobot = list->environments(2);
  EXPECT_EQ(acrobot.id(), "Acrobot-v1");
  EXPECT_EQ(acrobot.observation_names_size(), 6);
  EXPECT_EQ(acrobot.action_names_size(), 3);
  EXPECT_EQ(acrobot.observation_space().high_size(), 6);
  EXPECT_EQ(acrobot.reward_threshold(), -100.0);
}

TEST_F(EnvironmentServiceTest, SessionStepsMatchTheLibraryAndTruncate) {
  auto session = client_->NewSession("MountainCar-v0", 1003, {});
  ASSERT_TRUE(session.ok()) << session.status();
  auto local = *envs::MakeEnv("MountainCar-v0");
  std::vector<float> obs(2);
  local->Reset(1003, obs);
  EXPECT_EQ(std::vector<double>(session->state().begin(), session->state().end()),
            local->GetState());
  for (int t = 1; t <= 200; ++t) {
    auto step = client_->Step(session->session_id(), 2);
    ASSERT_TRUE(step.ok()) << step.status();
    const envs::StepResult r = local->Step(2, obs);
    ASSERT_EQ(std::vector<double>(step->state().begin(), step->state().end()), local->GetState());
    ASSERT_EQ(step->truncated(), r.truncated);
    ASSERT_EQ(step->elapsed_steps(), t);
  }
  EXPECT_TRUE(client_->Close(session->session_id()).ok());
  EXPECT_EQ(client_->Step(session->session_id(), 0).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(EnvironmentServiceTest, BadRequestsGetPreciseStatuses) {
  auto unknown = client_->NewSession("Pong-v5", 1, {});
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("env_id"), std::string::npos);
  auto no_init = client_->NewSession("CartPole-v1", std::nullopt, {});
  EXPECT_EQ(no_init.status().code(), absl::StatusCode::kInvalidArgument);
  const std::vector<double> short_state = {0.0};
  auto bad_state = client_->NewSession("CartPole-v1", std::nullopt, short_state);
  EXPECT_EQ(bad_state.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad_state.status().message().find("state"), std::string::npos);
  auto session = client_->NewSession("CartPole-v1", 0, {});
  ASSERT_TRUE(session.ok());
  auto bad_action = client_->Step(session->session_id(), 2);
  EXPECT_EQ(bad_action.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad_action.status().message().find("allowed 0..1"), std::string::npos);
  // The failed step changed nothing: the session still steps from where it was.
  EXPECT_EQ(client_->Step(session->session_id(), 1)->elapsed_steps(), 1);
  EXPECT_EQ(client_->Step("not-an-id", 0).status().code(), absl::StatusCode::kInvalidArgument);
  const std::vector<double> state = {0, 0, 0, 0};
  EXPECT_EQ(client_->StepFromState("CartPole-v1", state, -1, false).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(client_->StepFromState("", state, 0, false).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(EnvironmentServiceTest, SessionCapAnswersResourceExhausted) {
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(client_->NewSession("Acrobot-v1", i, {}).ok());
  auto over = client_->NewSession("Acrobot-v1", 9, {});
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);
}

TEST(StatusMappingTest, KeepsCodeAndMessage) {
  const grpc::Status s = ToGrpcStatus(absl::NotFoundError("job 'x' not found"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "job 'x' not found");
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(ToGrpcStatus(absl::ResourceExhaustedError("")).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
}

}  // namespace
}  // namespace xrl::server
