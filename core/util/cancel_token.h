// Cooperative cancellation flag shared between a job's owner and the code doing the work.
#ifndef XRL_CORE_UTIL_CANCEL_TOKEN_H_
#define XRL_CORE_UTIL_CANCEL_TOKEN_H_

#include <atomic>

namespace xrl::util {

// Thread-safe. Long-running core functions poll cancelled() at documented points and return
// absl::CancelledError once it is set.
class CancelToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_CANCEL_TOKEN_H_
