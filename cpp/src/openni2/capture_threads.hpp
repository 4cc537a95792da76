// SPDX-License-Identifier: BSD-3-Clause
// The capture loops' threads: a pool whose threads live as long as the process.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <utility>

namespace layerscan::detail {

/// Threads for the capture loops that live as long as the process. OpenNI2 keeps state for
/// every thread that ever called waitForAnyStream; with capture threads that come and go
/// (a grabber started and stopped many times) it crashed in pthread_kill on a dead thread's id
/// under load (seen 4 runs in 5 of the test suite). Reused threads never die.
class CaptureThreads {
 public:
  static CaptureThreads& instance() {
    static auto* pool = new CaptureThreads;  // never destroyed: its threads outlive main()
    return *pool;
  }

  /// Runs job on an idle capture thread (a new one when none is idle). The future is ready
  /// once the thread is idle again, so that a following run() finds it.
  std::future<void> run(std::function<void()> job) {
    Job j{std::move(job), {}};
    auto done = j.done.get_future();
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(j));
    if (jobs_.size() > idle_) {  // more waiting jobs than idle threads: one more thread
      ++idle_;                   // it counts as idle from now on
      std::thread([this] { serve(); }).detach();
    }
    wake_.notify_one();
    return done;
  }

 private:
  struct Job {
    std::function<void()> fn;
    std::promise<void> done;
  };

  void serve() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return !jobs_.empty(); });
      --idle_;
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      std::exception_ptr error;
      try {
        job.fn();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      ++idle_;  // idle again before the job is announced done, so the next run() finds it
      if (error)
        job.done.set_exception(error);
      else
        job.done.set_value();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  std::size_t idle_ = 0;
};

}  // namespace layerscan::detail
