// Steps per second through the environment bridge (server/remote_env.h): one EnvProvider target,
// a batch of N sub-environments stepped with fixed pseudo-random discrete actions for a given
// time, auto-resetting through VectorEnv as PPO does. Prints one JSON line per N.
// Usage: remote_env_bench ENV_ID HOST:PORT SECONDS N [N...]   (see remote_env_bench.sh)
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/envs/vector_env.h"
#include "server/remote_env.h"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s ENV_ID HOST:PORT SECONDS N [N...]\n", argv[0]);
    return 2;
  }
  const std::string id = argv[1];
  const xrl::server::RemoteEnvTarget where{argv[2], std::chrono::milliseconds(10000)};
  const double seconds = std::atof(argv[3]);
  absl::StatusOr<xrl::server::RemoteEnvDescription> d = xrl::server::DescribeRemoteEnv(id, where);
  if (!d.ok()) {
    std::fprintf(stderr, "%s\n", d.status().ToString().c_str());
    return 1;
  }
  const int num_actions = d->spec.num_actions();
  if (absl::Status s =
          xrl::envs::EnvRegistry::Global().Add(xrl::server::RemoteEnvEntry(*std::move(d), where));
      !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  for (int a = 4; a < argc; ++a) {
    const int n = std::atoi(argv[a]);
    absl::StatusOr<xrl::envs::VectorEnv> venv = xrl::envs::VectorEnv::Create(id, n);
    if (!venv.ok()) {
      std::fprintf(stderr, "%s\n", venv.status().ToString().c_str());
      return 1;
    }
    venv->Reset(0);
    std::vector<int> actions(n);
    uint64_t x = 88172645463325252ull;  // xorshift64: fixed actions, no allocation
    int64_t steps = 0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0.0;
    while (elapsed < seconds) {
      for (int& act : actions) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        act = static_cast<int>(x % static_cast<uint64_t>(num_actions));
      }
      venv->Step(actions);
      if (!venv->status().ok()) {
        std::fprintf(stderr, "%s\n", venv->status().ToString().c_str());
        return 1;
      }
      steps += n;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::printf(
        "{\"bench\": \"bridge\", \"num_envs\": %d, \"steps\": %lld, \"seconds\": %.3f, "
        "\"steps_per_second\": %.0f}\n",
        n, static_cast<long long>(steps), elapsed, steps / elapsed);
    std::fflush(stdout);
  }
  return 0;
}
