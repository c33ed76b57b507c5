#include "core/util/helper_thread.h"

namespace xrl::util {
namespace {

constexpr int kSpins = 20000;  // ~tens of microseconds before blocking

}  // namespace

HelperThread::HelperThread() : thread_([this] { Loop(); }) {}

HelperThread::~HelperThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true);
  }
  cv_.notify_all();
  thread_.join();
}

void HelperThread::Start(const std::function<void()>* task) {
  done_.store(false, std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mu_);
    task_.store(task, std::memory_order_release);
  }
  cv_.notify_all();
}

void HelperThread::Wait() {
  for (int i = 0; i < kSpins; ++i) {
    if (done_.load(std::memory_order_acquire)) return;
  }
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return done_.load(std::memory_order_acquire); });
}

void HelperThread::Loop() {
  while (true) {
    const std::function<void()>* task = nullptr;
    for (int i = 0; i < kSpins && task == nullptr; ++i) {
      task = task_.exchange(nullptr, std::memory_order_acq_rel);
    }
    if (task == nullptr) {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stop_.load() || task_.load() != nullptr; });
      if (stop_.load()) return;
      task = task_.exchange(nullptr, std::memory_order_acq_rel);
    }
    (*task)();
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_.store(true, std::memory_order_release);
    }
    cv_.notify_all();
  }
}

}  // namespace xrl::util
