#include "server/job.h"

#include <chrono>
#include <random>

namespace xrl::server {

const std::string& JobStateName(v1::JobState state) { return v1::JobState_Name(state); }

absl::Status ValidateJobId(const std::string& id) {
  bool ok = id.size() == 17 && id[0] == 'j';
  for (size_t i = 1; ok && i < id.size(); ++i) {
    ok = (id[i] >= '0' && id[i] <= '9') || (id[i] >= 'a' && id[i] <= 'f');
  }
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError("id: must be 'j' followed by 16 lowercase hex digits");
}

std::string NewJobId() {
  static thread_local std::mt19937_64 gen{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  uint64_t bits = gen();
  std::string id = "j";
  for (int i = 0; i < 16; ++i, bits >>= 4) id += kHex[bits & 15];
  return id;
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace xrl::server
