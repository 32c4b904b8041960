// A fixed pool of threads that runs one indexed job at a time (the batch of environments steps
// its loops on it).
//
// Contract
// - ThreadPool(n) starts n - 1 workers; the thread that calls run() is the n-th, so a pool of
//   1 runs everything on the caller.
// - run(count, job) calls job(i) once for every i in [0, count), spread over the threads, and
//   returns when every call has returned. An exception thrown by a call is kept (the first
//   one) and rethrown by run() after the other calls have finished.
// - Thread t (the caller is 0) runs the indices t, t + size(), t + 2 size(), ... first, then
//   takes any left: run after run an index stays on the same thread, so an environment's
//   memory stays in one core's caches, unless a thread is late and another takes its share.
// - Waiting spins first: a worker polls for the next run, and the caller for the workers'
//   end, for up to `spin` before sleeping on a condition variable. Steps of a batch come
//   every few tens of microseconds, while a wake-up from sleep costs about as much again;
//   a pool left idle longer than `spin` sleeps and costs no CPU.
// - One run() at a time: a second caller while one runs gets std::logic_error (the pool is
//   not re-entrant, and a job must not call run() on its own pool).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace spidar {

class ThreadPool {
 public:
  static constexpr std::chrono::microseconds kDefaultSpin{200};

  /// `threads` >= 1 (0: the machine's hardware threads); `spin` >= 0 (0: sleep at once).
  explicit ThreadPool(int threads, std::chrono::microseconds spin = kDefaultSpin);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void run(int count, const std::function<void(int)>& job);

 private:
  void work(int thread);  // its own indices, then any left
  void take(int index);    // runs job(index) unless another thread has
  void worker_loop(int thread);

  std::vector<std::thread> workers_;
  std::chrono::microseconds spin_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  // The job of the current generation; set under the mutex before the generation moves on.
  const std::function<void(int)>* job_ = nullptr;
  int count_ = 0;
  std::vector<std::atomic<unsigned char>> claimed_;  // per index: a thread has taken it
  // Changed under the mutex (a sleeping waiter cannot miss them), read without it while spinning.
  std::atomic<long long> generation_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> busy_{0};  // workers still in the current generation
  std::exception_ptr error_;
  std::atomic<bool> running_{false};
};

}  // namespace spidar
