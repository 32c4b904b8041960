// A fixed pool of threads that runs one indexed job at a time (the batch of environments steps
// its loops on it).
//
// Contract
// - ThreadPool(n) starts n - 1 workers; the thread that calls run() is the n-th, so a pool of
//   1 runs everything on the caller.
// - run(count, job) calls job(i) once for every i in [0, count), spread over the threads, and
//   returns when every call has returned. An exception thrown by a call is kept (the first
//   one) and rethrown by run() after the other calls have finished.
// - One run() at a time: a second caller while one runs gets std::logic_error (the pool is
//   not re-entrant, and a job must not call run() on its own pool).
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace spidar {

class ThreadPool {
 public:
  /// `threads` >= 1 (0: the machine's hardware threads).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void run(int count, const std::function<void(int)>& job);

 private:
  void work();         // takes indices until none is left
  void worker_loop();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  // The job of the current generation; set under the mutex before the workers are woken.
  const std::function<void(int)>* job_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  long long generation_ = 0;
  int busy_ = 0;       // workers still in the current generation
  bool stop_ = false;
  std::exception_ptr error_;
  std::atomic<bool> running_{false};
};

}  // namespace spidar
