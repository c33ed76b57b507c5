// ONNX teachers as `xrlctl teachers import` uploads them (serialised ModelProto bytes from any
// user): the first byte picks the environment, the rest is the model. A model that imports must
// act on any finite observation of the environment's width with an action in range: the importer
// promises that every shape was checked at load.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "core/envs/registry.h"
#include "core/export/onnx_policy.h"

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::vector<xrl::envs::EnvSpec>& envs = xrl::envs::RegisteredEnvs();
  const xrl::envs::EnvSpec& env = envs[data[0] % envs.size()];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  absl::StatusOr<xrl::exports::OnnxPolicy> policy =
      xrl::exports::OnnxPolicy::FromBytes(bytes, env, {});
  if (!policy.ok()) {
    Check(!policy.status().message().empty() && policy.status().message().size() < 4096);
    return 0;
  }
  const int width = static_cast<int>(env.observation_names.size());
  for (const float x : {0.0f, -3.5f, 1e30f}) {
    const std::vector<float> obs(static_cast<size_t>(width), x);
    const int a = policy->Act(obs);
    Check(a >= 0 && a < policy->num_actions());
  }
  return 0;
}
