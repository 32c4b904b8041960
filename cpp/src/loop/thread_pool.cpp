#include "spidar/loop/thread_pool.hpp"

#include <algorithm>
#include <stdexcept>

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#endif

namespace spidar {
namespace {

// A hint to the core that this is a wait loop (frees the pipeline for a sibling thread).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
  _mm_pause();
#elif defined(__aarch64__)
  __asm__ __volatile__("yield");
#endif
}

// Polls `done` for up to `limit` (yielding the core now and then, for a machine with more
// runnable threads than cores); returns whether it came true.
template <class Done>
bool spin_until(const Done& done, std::chrono::microseconds limit) {
  if (limit.count() <= 0) return done();
  const auto end = std::chrono::steady_clock::now() + limit;
  for (unsigned i = 1;; ++i) {
    if (done()) return true;
    cpu_relax();
    if (i % 256 == 0) {
      if (std::chrono::steady_clock::now() > end) return done();
      std::this_thread::yield();
    }
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads, std::chrono::microseconds spin) : spin_(spin) {
  if (threads < 0) throw std::invalid_argument("ThreadPool: threads must be >= 0 (0: the hardware's)");
  if (spin.count() < 0) throw std::invalid_argument("ThreadPool: spin must be >= 0");
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  try {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { worker_loop(t); });
  } catch (...) {
    // A thread that could not start: stop the ones that did before reporting it.
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_all();
    for (std::thread& w : workers_) w.join();
    throw;
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ThreadPool::take(int index) {
  std::atomic<unsigned char>& claim = claimed_[index];
  if (claim.load(std::memory_order_relaxed) || claim.exchange(1)) return;
  try {
    (*job_)(index);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::work(int thread) {
  const int n = size();
  for (int i = thread; i < count_; i += n) take(i);
  for (int i = 0; i < count_; ++i) take(i);
}

void ThreadPool::worker_loop(int thread) {
  long long seen = 0;
  const auto called = [&] { return stop_.load() || generation_.load() != seen; };
  for (;;) {
    if (!spin_until(called, spin_)) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, called);
    }
    if (stop_.load()) return;
    seen = generation_.load();
    work(thread);
    if (busy_.fetch_sub(1) == 1) {
      // The last one out: the caller may be asleep. Under the mutex, so that it is either
      // before its check of busy_ or already waiting.
      std::lock_guard<std::mutex> lock(mutex_);
      finished_.notify_one();
    }
  }
}

void ThreadPool::run(int count, const std::function<void(int)>& job) {
  if (running_.exchange(true)) throw std::logic_error("ThreadPool::run: called while another run is in progress");
  struct Release {
    std::atomic<bool>& flag;
    ~Release() { flag.store(false); }
  } release{running_};
  if (count <= 0) return;
  if (workers_.empty() || count == 1) {  // on the caller alone, with the same error rule
    std::exception_ptr first;
    for (int i = 0; i < count; ++i) {
      try {
        job(i);
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    if (first) std::rethrow_exception(first);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    count_ = count;
    if (static_cast<int>(claimed_.size()) < count) claimed_ = std::vector<std::atomic<unsigned char>>(count);
    for (int i = 0; i < count; ++i) claimed_[i].store(0, std::memory_order_relaxed);  // published by the generation
    error_ = nullptr;
    busy_.store(static_cast<int>(workers_.size()));
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  work(0);
  const auto ended = [&] { return busy_.load() == 0; };
  if (!spin_until(ended, spin_)) {
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, ended);
  }
  std::exception_ptr error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = nullptr;
    error = error_;
    error_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace spidar
