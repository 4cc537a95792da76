// SPDX-License-Identifier: BSD-3-Clause
// A fixed set of worker threads that run one parallel loop at a time (the layers of a frame).
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace layerscan {

class ThreadPool {
 public:
  /// threads = 0 picks one per core; 1 runs everything on the caller's thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs task(i) for i in [0, count), the caller taking part; returns when all are done.
  /// Concurrent callers are served one after the other. The first exception is rethrown.
  void parallel_for(int count, const std::function<void(int)>& task);

 private:
  void work();
  void run_tasks();
  void shut_down();  ///< stops and joins the workers

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  // one parallel_for at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* task_ = nullptr;
  int count_ = 0, next_ = 0, finished_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace layerscan
