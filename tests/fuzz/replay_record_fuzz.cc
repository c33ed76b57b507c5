// Golden-format replay lines as `xrlctl env replay` reads them from a file, parsed with the
// bounded JSON parser and replayed against an environment that answers every call with a fixed
// response (the comparison must cope with any answer a server gives, too: fewer or more values,
// an episode that never ends).
#include <cstddef>
#include <cstdint>

#include "absl/strings/string_view.h"
#include "client/env_api.h"
#include "client/replay.h"
#include "core/util/json_parse.h"

namespace {

namespace v1 = xrl::v1;

class FixedEnv final : public xrl::client::EnvApi {
 public:
  absl::StatusOr<v1::ResetSessionResponse> NewSession(const std::string& env_id,
                                                      std::optional<uint64_t> /*seed*/,
                                                      std::span<const double> state) override {
    v1::ResetSessionResponse r;
    r.set_session_id("s1");
    r.set_env_id(env_id);
    for (double x : state) r.add_state(x);
    for (int i = 0; i < 4; ++i) r.add_observation(0.25f * static_cast<float>(i));
    return r;
  }
  absl::StatusOr<v1::StepResponse> Step(const std::string& /*session*/,
                                        const xrl::client::EnvAction& action) override {
    return Answer(action);
  }
  absl::Status Close(const std::string& /*session*/) override { return absl::OkStatus(); }
  absl::StatusOr<v1::StepResponse> StepFromState(const std::string& /*env_id*/,
                                                 std::span<const double> /*state*/,
                                                 const xrl::client::EnvAction& action,
                                                 bool /*already_terminated*/) override {
    return Answer(action);
  }

 private:
  absl::StatusOr<v1::StepResponse> Answer(const xrl::client::EnvAction& action) {
    v1::StepResponse r;
    for (int i = 0; i < 3; ++i) r.add_state(0.5 * i);
    r.add_observation(1.0f);
    r.set_reward(std::holds_alternative<int>(action) ? 1.0 : -0.5);
    r.set_terminated(++steps_ % 7 == 0);
    r.set_elapsed_steps(steps_);
    return r;
  }
  int steps_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view line(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<nlohmann::json> record = xrl::util::ParseJson(line, "line 1");
  if (!record.ok()) return 0;
  FixedEnv env;
  (void)xrl::client::ReplayRecord(env, *record);
  return 0;
}
