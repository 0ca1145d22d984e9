#include "nn/compute_threads.hpp"

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace dspbench::nn {

namespace {

thread_local int t_compute_threads = 1;

inline void cpu_relax() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}

// Spins a little (a hand-off is expected within microseconds during a training step), then
// sleeps in the kernel so an idle helper costs nothing.
constexpr int kSpins = 4000;

template <class T>
void wait_until_changed(const std::atomic<T>& a, T old) {
  for (int i = 0; i < kSpins; ++i) {
    if (a.load(std::memory_order_acquire) != old) return;
    cpu_relax();
  }
  while (a.load(std::memory_order_acquire) == old) a.wait(old, std::memory_order_acquire);
}

// One helper thread serving one caller thread.
class Helper {
 public:
  Helper() : thread_([this] { loop(); }) {}
  ~Helper() {
    stop_ = true;
    request_.fetch_add(1, std::memory_order_release);
    request_.notify_one();
    thread_.join();
  }

  // Runs fn(ctx, 1) on the helper while the caller runs part 0; returns when both are done.
  void run(void (*fn)(void*, int), void* ctx) {
    fn_ = fn;
    ctx_ = ctx;
    failure_ = nullptr;
    const uint32_t ticket = request_.fetch_add(1, std::memory_order_release) + 1;
    request_.notify_one();
    std::exception_ptr own;
    try {
      fn(ctx, 0);
    } catch (...) {
      own = std::current_exception();
    }
    uint32_t seen = done_.load(std::memory_order_acquire);
    while (seen != ticket) {
      wait_until_changed(done_, seen);
      seen = done_.load(std::memory_order_acquire);
    }
    if (own) std::rethrow_exception(own);
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  void loop() {
    uint32_t seen = 0;
    for (;;) {
      wait_until_changed(request_, seen);
      seen = request_.load(std::memory_order_acquire);
      if (stop_) return;
      try {
        fn_(ctx_, 1);
      } catch (...) {
        failure_ = std::current_exception();
      }
      done_.store(seen, std::memory_order_release);
      done_.notify_one();
    }
  }

  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::exception_ptr failure_;
  std::atomic<bool> stop_{false};
  std::atomic<uint32_t> request_{0};
  std::atomic<uint32_t> done_{0};
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace

void set_compute_threads(int threads) { t_compute_threads = std::clamp(threads, 1, kMaxComputeThreads); }

int compute_threads() { return t_compute_threads; }

namespace detail {

void run_parts(int parts, void (*fn)(void*, int), void* ctx) {
  if (parts <= 1) {
    fn(ctx, 0);
    return;
  }
  thread_local std::unique_ptr<Helper> helper;
  if (!helper) helper = std::make_unique<Helper>();
  helper->run(fn, ctx);
}

}  // namespace detail

}  // namespace dspbench::nn
