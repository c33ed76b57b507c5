#include "client/replay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/env_api.h"

namespace xrl::client {
namespace {

using nlohmann::json;

// An in-memory EnvApi over a toy environment, "Line-v0": the state is one number x, action 1
// adds 1 and action 0 subtracts 1, a continuous action {v} adds v, the observation is float(x) / 2,
// every step rewards 1, and |x| >= 3 terminates. A reset seed s starts at x = s % 2. Counts open
// sessions; can fail a step.
class FakeEnv final : public EnvApi {
 public:
  absl::StatusOr<v1::ResetSessionResponse> NewSession(const std::string& env_id,
                                                      std::optional<uint64_t> seed,
                                                      std::span<const double> state) override {
    if (env_id != "Line-v0") return absl::InvalidArgumentError("unknown environment " + env_id);
    if (!seed.has_value() && state.size() != 1) {
      return absl::InvalidArgumentError("state needs 1 value");
    }
    const double x = seed.has_value() ? static_cast<double>(*seed % 2) : state[0];
    const std::string id = absl::StrCat("s", next_id_++);
    sessions_[id] = x;
    last_seed_ = seed;
    v1::ResetSessionResponse r;
    r.set_session_id(id);
    r.set_env_id(env_id);
    r.add_state(x);
    r.add_observation(static_cast<float>(x / 2));
    return r;
  }

  absl::StatusOr<v1::StepResponse> Step(const std::string& session_id,
                                        const EnvAction& action) override {
    auto it = sessions_.find(session_id);
    if (it == sessions_.end()) return absl::NotFoundError("no session " + session_id);
    if (steps_taken_++ == fail_at_step_) return absl::InternalError("the server broke");
    return Advance(it->second, action);
  }

  absl::Status Close(const std::string& session_id) override {
    sessions_.erase(session_id);
    return absl::OkStatus();
  }

  absl::StatusOr<v1::StepResponse> StepFromState(const std::string& env_id,
                                                 std::span<const double> state,
                                                 const EnvAction& action,
                                                 bool already_terminated) override {
    if (env_id != "Line-v0") return absl::InvalidArgumentError("unknown environment " + env_id);
    if (state.size() != 1) return absl::InvalidArgumentError("state needs 1 value");
    double x = state[0];
    v1::StepResponse r = Advance(x, action);
    if (already_terminated) r.set_reward(0.0);
    return r;
  }

  size_t open_sessions() const { return sessions_.size(); }
  std::optional<uint64_t> last_seed() const { return last_seed_; }
  // The n-th Step call (0-based, over all sessions) fails with InternalError.
  void FailStep(int n) { fail_at_step_ = n; }

 private:
  static v1::StepResponse Advance(double& x, const EnvAction& action) {
    if (const int* index = std::get_if<int>(&action)) {
      x += *index == 1 ? 1.0 : -1.0;
    } else {
      x += static_cast<double>(std::get<std::vector<float>>(action).at(0));
    }
    v1::StepResponse r;
    r.add_state(x);
    r.add_observation(static_cast<float>(x / 2));
    r.set_reward(1.0);
    r.set_terminated(std::fabs(x) >= 3);
    r.set_truncated(false);
    return r;
  }

  std::map<std::string, double> sessions_;
  int next_id_ = 0;
  int steps_taken_ = 0;
  int fail_at_step_ = -1;
  std::optional<uint64_t> last_seed_;
};

// An episode of Line-v0 from x = 1 (seed 7): three steps right, terminated at x = 4.
json RightEpisode() {
  return json::parse(R"({
    "kind": "episode", "env_id": "Line-v0", "episode": 4, "tag": "t", "reset_seed": 7,
    "initial_state": [1.0], "reset_obs": [0.5],
    "steps": [
      {"a": 1, "s": [1.0], "s_next": [2.0], "obs": [1.0], "r": 1.0, "term": false, "trunc": false},
      {"a": 1, "s": [2.0], "s_next": [3.0], "obs": [1.5], "r": 1.0, "term": true, "trunc": false}
    ],
    "length": 2, "return": 2.0, "terminated": true, "truncated": false})");
}

TEST(ReplayTest, TransitionThatMatchesChecksEveryExpectedField) {
  FakeEnv env;
  const json record = json::parse(R"({"kind": "transition", "env_id": "Line-v0", "s": [0.0],
      "a": 1, "s_next": [1.0], "obs": [0.5], "r": 1.0, "term": false})");
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, record);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->is_episode);
  EXPECT_EQ(out->steps, 1);
  EXPECT_EQ(out->fields_checked, 4);
  EXPECT_EQ(out->first_divergence, "");
  const json line = json::parse(out->output_line);
  EXPECT_EQ(line["kind"], "transition");
  EXPECT_EQ(line["s_next"], json::parse("[1.0]"));
  EXPECT_EQ(line["obs"], json::parse("[0.5]"));
  EXPECT_FALSE(line.contains("trunc"));
}

TEST(ReplayTest, TransitionWithoutExpectationsChecksNothing) {
  FakeEnv env;
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(
      env, json::parse(R"({"env_id": "Line-v0", "s": [0.0], "a": 0, "already_terminated": true})"));
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->fields_checked, 0);
  EXPECT_EQ(json::parse(out->output_line)["r"], 0.0);
}

TEST(ReplayTest, TransitionNamesTheFirstFieldThatDiffers) {
  FakeEnv env;
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(
      env, json::parse(R"({"env_id": "Line-v0", "s": [0.0], "a": 1, "r": 2.0, "term": true})"));
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->fields_checked, 2);
  EXPECT_EQ(out->first_divergence, "r");
}

TEST(ReplayTest, EpisodeFromItsSeedMatchesAndClosesTheSession) {
  FakeEnv env;
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, RightEpisode());
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_TRUE(out->is_episode);
  EXPECT_EQ(out->steps, 2);
  // initial_state, reset_obs, 6 per step, length, return, terminated, truncated.
  EXPECT_EQ(out->fields_checked, 2 + 2 * 6 + 4);
  EXPECT_EQ(out->first_divergence, "");
  EXPECT_EQ(env.last_seed(), std::optional<uint64_t>(7));
  EXPECT_EQ(env.open_sessions(), 0u);
  const json line = json::parse(out->output_line);
  EXPECT_EQ(line["episode"], 4);
  EXPECT_EQ(line["tag"], "t");
  EXPECT_EQ(line["length"], 2);
  EXPECT_EQ(line["return"], 2.0);
  EXPECT_TRUE(line["first_divergence"].is_null());
  ASSERT_EQ(line["steps"].size(), 2u);
  EXPECT_EQ(line["steps"][1]["term"], true);
}

TEST(ReplayTest, ContinuousActionsReachTheServerAsFloatsAndAreEchoed) {
  FakeEnv env;
  // From x = 1: +0.25 then -3.5 (x = -2.25), float32 values written as their exact doubles.
  json record = RightEpisode();
  record["steps"] = json::parse(R"([
      {"a": [0.25], "s_next": [1.25], "obs": [0.625], "term": false},
      {"a": [-3.5], "s_next": [-2.25], "obs": [-1.125], "term": false}])");
  for (const char* key : {"length", "return", "terminated", "truncated"}) record.erase(key);
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, record);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->first_divergence, "");
  const json line = json::parse(out->output_line);
  EXPECT_EQ(line["steps"][0]["a"], json::parse("[0.25]"));
  EXPECT_EQ(line["steps"][1]["a"], json::parse("[-3.5]"));
  absl::StatusOr<ReplayOutcome> transition = ReplayRecord(
      env, json::parse(R"({"env_id": "Line-v0", "s": [0.0], "a": [0.5], "s_next": [0.5]})"));
  ASSERT_TRUE(transition.ok()) << transition.status();
  EXPECT_EQ(transition->fields_checked, 1);
  EXPECT_EQ(transition->first_divergence, "");
}

TEST(ReplayTest, EpisodeWithoutASeedStartsFromItsInitialState) {
  FakeEnv env;
  json record = RightEpisode();
  record.erase("reset_seed");
  record["initial_state"] = json::parse("[-2.0]");
  record["steps"] = json::parse(R"([{"a": 0, "s_next": [-3.0], "term": true}])");
  for (const char* key : {"reset_obs", "length", "return", "terminated", "truncated"}) {
    record.erase(key);
  }
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, record);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(env.last_seed(), std::nullopt);
  EXPECT_EQ(out->first_divergence, "");
  EXPECT_EQ(out->fields_checked, 3);
}

TEST(ReplayTest, EpisodeNamesTheStepAndFieldThatDiffer) {
  FakeEnv env;
  json record = RightEpisode();
  record["steps"][1]["obs"] = json::parse("[1.25]");
  record["return"] = 3.0;
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, record);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->first_divergence, "step 1: obs");
  EXPECT_EQ(json::parse(out->output_line)["first_divergence"], "step 1: obs");
}

TEST(ReplayTest, AServerErrorMidEpisodeIsReturnedAndTheSessionClosed) {
  FakeEnv env;
  env.FailStep(1);
  absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, RightEpisode());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInternal);
  EXPECT_NE(out.status().message().find("steps[1]"), std::string::npos) << out.status();
  EXPECT_EQ(env.open_sessions(), 0u);
}

TEST(ReplayTest, ServerErrorsPassThrough) {
  FakeEnv env;
  EXPECT_EQ(ReplayRecord(env, json::parse(R"({"env_id": "Pong-v0", "s": [0.0], "a": 0})"))
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ReplayTest, MalformedRecordsNameTheField) {
  FakeEnv env;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"([1, 2])", "JSON object"},
      {R"({"s": [0.0], "a": 0})", "env_id"},
      {R"({"env_id": "Line-v0", "a": 0})", "'s'"},
      {R"({"env_id": "Line-v0", "s": [0.0, "x"], "a": 0})", "'s'"},
      {R"({"env_id": "Line-v0", "s": [0.0]})", "'a'"},
      {R"({"env_id": "Line-v0", "s": [0.0], "a": 0.5})", "'a'"},
      {R"({"env_id": "Line-v0", "s": [0.0], "a": [0.5, "x"]})", "'a'"},
      {R"({"env_id": "Line-v0", "s": [0.0], "a": 0, "already_terminated": 1})",
       "already_terminated"},
      {R"({"kind": "movie", "env_id": "Line-v0"})", "kind"},
      {R"({"kind": "episode", "env_id": "Line-v0", "steps": 3})", "steps"},
      {R"({"env_id": "Line-v0", "reset_seed": 1, "steps": [{"a": 1}, {"b": 1}]})", "steps[1].a"},
      {R"({"env_id": "Line-v0", "reset_seed": -1, "steps": []})", "reset_seed"},
      {R"({"env_id": "Line-v0", "steps": []})", "reset_seed or initial_state"},
  };
  for (const auto& [text, field] : cases) {
    absl::StatusOr<ReplayOutcome> out = ReplayRecord(env, json::parse(text));
    EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(out.status().message().find(field), std::string::npos)
        << text << " -> " << out.status();
  }
  EXPECT_EQ(env.open_sessions(), 0u);
}

}  // namespace
}  // namespace xrl::client
