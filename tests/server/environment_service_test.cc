// The environment service over a real gRPC channel to an in-process server on an ephemeral port.
#include "server/environment_service.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "client/env_client.h"
#include "core/envs/registry.h"
#include "server/status_mapping.h"

namespace xrl::server {
namespace {

using client::EnvAction;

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
  ASSERT_EQ(list->environments_size(), 5);
  const auto& acrobot = list->environments(2);
  EXPECT_EQ(acrobot.id(), "Acrobot-v1");
  EXPECT_EQ(acrobot.observation_names_size(), 6);
  EXPECT_EQ(acrobot.action_names_size(), 3);
  EXPECT_EQ(acrobot.observation_space().high_size(), 6);
  EXPECT_EQ(acrobot.reward_threshold(), -100.0);
  EXPECT_FALSE(acrobot.has_action_space());
}

TEST_F(EnvironmentServiceTest, ListsBoxActionSpacesOfTheContinuousEnvironments) {
  auto list = client_->ListEnvironments();
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->environments_size(), 5);
  const auto& pendulum = list->environments(3);
  EXPECT_EQ(pendulum.id(), "Pendulum-v1");
  EXPECT_EQ(pendulum.num_actions(), 0);
  ASSERT_TRUE(pendulum.has_action_space());
  EXPECT_EQ(std::vector<double>(pendulum.action_space().low().begin(),
                                pendulum.action_space().low().end()),
            std::vector<double>{-2.0});
  EXPECT_EQ(std::vector<double>(pendulum.action_space().high().begin(),
                                pendulum.action_space().high().end()),
            std::vector<double>{2.0});
  ASSERT_EQ(pendulum.action_names_size(), 1);
  EXPECT_EQ(pendulum.action_names(0), "Torque");
  EXPECT_EQ(pendulum.observation_names(2), "Angular velocity");
  EXPECT_FALSE(pendulum.has_reward_threshold());  // Gymnasium registers none
  EXPECT_EQ(pendulum.max_episode_steps(), 200);
  const auto& car = list->environments(4);
  EXPECT_EQ(car.id(), "MountainCarContinuous-v0");
  ASSERT_EQ(car.action_space().low_size(), 1);
  EXPECT_EQ(car.action_space().low(0), -1.0);
  EXPECT_EQ(car.action_space().high(0), 1.0);
  EXPECT_EQ(car.action_names(0), "Force");
  EXPECT_TRUE(car.has_reward_threshold());
  EXPECT_EQ(car.reward_threshold(), 90.0);
  EXPECT_EQ(car.max_episode_steps(), 999);
}

TEST_F(EnvironmentServiceTest, ContinuousSessionStepsMatchTheLibraryAndTruncate) {
  auto session = client_->NewSession("Pendulum-v1", 1003, {});
  ASSERT_TRUE(session.ok()) << session.status();
  auto local = *envs::MakeEnv("Pendulum-v1");
  std::vector<float> obs(3);
  local->Reset(1003, obs);
  for (int t = 1; t <= 200; ++t) {
    // Torques inside and outside the bounds (the dynamics clip them).
    const std::vector<float> torque = {static_cast<float>(t % 7) - 3.0f};
    auto step = client_->Step(session->session_id(), torque);
    ASSERT_TRUE(step.ok()) << step.status();
    const envs::StepResult r = local->Step(torque, obs);
    ASSERT_EQ(std::vector<double>(step->state().begin(), step->state().end()), local->GetState());
    ASSERT_EQ(std::vector<float>(step->observation().begin(), step->observation().end()), obs);
    ASSERT_EQ(step->reward(), r.reward);
    ASSERT_EQ(step->truncated(), r.truncated);
  }
  auto last = client_->Step(session->session_id(), std::vector<float>{0.0f});
  ASSERT_TRUE(last.ok());
  EXPECT_EQ(last->elapsed_steps(), 201);
  const std::vector<double> state = {-0.5, 0.01};
  auto from_state =
      client_->StepFromState("MountainCarContinuous-v0", state, std::vector<float>{0.75f}, false);
  ASSERT_TRUE(from_state.ok()) << from_state.status();
  auto car = *envs::MakeEnv("MountainCarContinuous-v0");
  std::vector<float> car_obs(2);
  ASSERT_TRUE(car->SetState(state, car_obs).ok());
  const envs::StepResult r = car->Step(std::vector<float>{0.75f}, car_obs);
  EXPECT_EQ(std::vector<double>(from_state->state().begin(), from_state->state().end()),
            car->GetState());
  EXPECT_EQ(from_state->reward(), r.reward);
}

TEST_F(EnvironmentServiceTest, ActionsOfTheWrongKindOrShapeNameTheField) {
  auto pendulum = client_->NewSession("Pendulum-v1", 0, {});
  ASSERT_TRUE(pendulum.ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<std::pair<EnvAction, std::string>> cases = {
      {EnvAction(1), "action: Pendulum-v1 has a Box action space"},
      {EnvAction(std::vector<float>{nan}), "continuous_action: action[0] (Torque) is NaN"},
      {EnvAction(std::vector<float>{-inf}), "continuous_action.values[0] (Torque) is -inf"},
      {EnvAction(std::vector<float>{0.5f, 0.5f}), "continuous_action: action has 2 values"},
      {EnvAction(std::vector<float>{}), "continuous_action: action has 0 values"},
  };
  for (const auto& [action, message] : cases) {
    auto step = client_->Step(pendulum->session_id(), action);
    EXPECT_EQ(step.status().code(), absl::StatusCode::kInvalidArgument) << message;
    EXPECT_NE(step.status().message().find(message), std::string::npos) << step.status();
  }
  // None of the refused steps moved the session.
  EXPECT_EQ(client_->Step(pendulum->session_id(), std::vector<float>{0.0f})->elapsed_steps(), 1);
  const std::vector<double> state = {0.5, 0.0};
  auto inf_from_state =
      client_->StepFromState("Pendulum-v1", state, std::vector<float>{inf}, false);
  EXPECT_EQ(inf_from_state.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(inf_from_state.status().message().find("continuous_action.values[0]"),
            std::string::npos);
  auto cartpole = client_->NewSession("CartPole-v1", 0, {});
  ASSERT_TRUE(cartpole.ok());
  auto floats_for_discrete = client_->Step(cartpole->session_id(), std::vector<float>{1.0f});
  EXPECT_EQ(floats_for_discrete.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(floats_for_discrete.status().message().find(
                "continuous_action: CartPole-v1 has discrete actions 0..1"),
            std::string::npos)
      << floats_for_discrete.status();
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
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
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

// Issue 25 item 2: the probe's StepFromState (inside the old +-1e6) never returned; it is refused
// naming the component and Gymnasium's clamp, and ListEnvironments states every range.
TEST_F(EnvironmentServiceTest, StepFromStateRefusesAcrobotVelocitiesBeyondTheStatedRange) {
  const std::vector<double> probe = {0, 0, 1e6, 1e6};
  auto r = client_->StepFromState("Acrobot-v1", probe, 0, false);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("state[2] (Angular velocity of theta1)"), std::string::npos)
      << r.status();
  EXPECT_NE(r.status().message().find("12.566370614359172"), std::string::npos) << r.status();
  auto list = client_->ListEnvironments();
  ASSERT_TRUE(list.ok()) << list.status();
  for (const auto& e : list->environments()) {
    EXPECT_EQ(e.state_low_size(), e.state_names_size()) << e.id();
    EXPECT_EQ(e.state_high_size(), e.state_names_size()) << e.id();
  }
  const auto& acrobot = list->environments(2);
  ASSERT_EQ(acrobot.state_high_size(), 4);
  EXPECT_EQ(acrobot.state_high(3), 9 * 3.141592653589793);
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
