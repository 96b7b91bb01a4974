#pragma once
/// @file
/// @brief A small fork-join thread pool whose results never depend on the thread count.
///
/// Work is split into a fixed number of *chunks* chosen by the caller (never by the pool); each
/// chunk writes only its own outputs, and callers reduce chunk results in chunk order. So one
/// thread and many threads give bit-identical numbers.
#include <atomic>
#include <chrono>
#include <functional>
#include <thread>
#include <vector>

namespace armxfer {

/// Fork-join pool: `run(chunks, f)` calls `f(chunk)` for chunk in [0, chunks) across the threads
/// and returns when all are done. The calling thread takes part. Not reentrant.
class ThreadPool {
 public:
  /// A pool of `threads` threads in total (the caller included); `threads <= 1` runs inline.
  explicit ThreadPool(int threads = 1) {
    const int extra = threads > 1 ? threads - 1 : 0;
    workers_.reserve(extra);
    for (int i = 0; i < extra; ++i) workers_.emplace_back([this] { worker_loop(); });
  }
  ThreadPool(const ThreadPool&) = delete;             ///< Not copyable.
  ThreadPool& operator=(const ThreadPool&) = delete;  ///< Not copyable.
  /// Stops and joins the workers.
  ~ThreadPool() {
    stop_.store(true);
    generation_.fetch_add(1);
    generation_.notify_all();
    for (auto& w : workers_) w.join();
  }

  /// Number of threads, the caller included.
  [[nodiscard]] int threads() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  /// Runs `f(chunk)` for every chunk in [0, chunks); blocks until all finished.
  /// An exception thrown by a chunk is rethrown here (the first one, by chunk order of detection).
  void run(int chunks, const std::function<void(int)>& f) {
    if (workers_.empty() || chunks <= 1) {
      for (int c = 0; c < chunks; ++c) f(c);
      return;
    }
    task_ = &f;
    chunks_ = chunks;
    next_.store(0);
    pending_.store(static_cast<int>(workers_.size()));
    error_ = nullptr;
    error_flag_.store(false);
    generation_.fetch_add(1);
    generation_.notify_all();
    drain();
    // Wait for the workers to finish their last chunk.
    spin_while([&] { return pending_.load() != 0; });
    int p;
    while ((p = pending_.load()) != 0) pending_.wait(p);
    task_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  /// Busy-waits while `busy()` holds, for at most `spin_window`: fork-joins come in quick
  /// succession (PPO's minibatches), and a futex sleep and wake-up costs about as much as a chunk.
  template <class Busy>
  static void spin_while(Busy busy) {
    const auto end = std::chrono::steady_clock::now() + spin_window;
    for (int i = 0; busy(); ++i) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if ((i & 63) == 63 && std::chrono::steady_clock::now() > end) return;
    }
  }
  static constexpr std::chrono::microseconds spin_window{200};

  void drain() {
    for (int c; (c = next_.fetch_add(1)) < chunks_;) {
      try {
        (*task_)(c);
      } catch (...) {
        bool expected = false;
        if (error_flag_.compare_exchange_strong(expected, true)) error_ = std::current_exception();
      }
    }
  }
  void worker_loop() {
    unsigned seen = 0;  // the generation at construction: a run that starts before this thread does is not missed
    for (;;) {
      spin_while([&] { return generation_.load() == seen; });
      generation_.wait(seen);
      seen = generation_.load();
      if (stop_.load()) return;
      drain();
      if (pending_.fetch_sub(1) == 1) pending_.notify_all();
    }
  }

  std::vector<std::thread> workers_;
  const std::function<void(int)>* task_ = nullptr;
  int chunks_ = 0;
  std::atomic<int> next_{0};
  std::atomic<int> pending_{0};
  std::atomic<unsigned> generation_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> error_flag_{false};
  std::exception_ptr error_;
};

}  // namespace armxfer
