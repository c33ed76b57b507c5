// One background thread that runs one task at a time for its owner, with low hand-off latency
// (a short spin before blocking), for fork-join work inside a hot loop.
#ifndef XRL_CORE_UTIL_HELPER_THREAD_H_
#define XRL_CORE_UTIL_HELPER_THREAD_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace xrl::util {

// Not thread-safe itself: one owner calls Start and Wait alternately.
class HelperThread {
 public:
  HelperThread();
  ~HelperThread();
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  // Starts `task` on the helper. Precondition: no task is running (Wait was called).
  // `task` must stay valid until Wait returns.
  void Start(const std::function<void()>* task);
  // Blocks until the started task has finished.
  void Wait();

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable cv_;
  std::atomic<const std::function<void()>*> task_{nullptr};
  std::atomic<bool> done_{true};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_HELPER_THREAD_H_
