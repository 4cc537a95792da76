// SPDX-License-Identifier: BSD-3-Clause
// A fixed set of worker threads that run one parallel loop at a time (the layers of a frame).
#pragma once

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace layerscan {

/// A reference to a callable taking a task index: unlike std::function it owns nothing and
/// takes no heap memory; the callable must outlive the call it is passed to.
class TaskRef {
 public:
  template <typename F, typename = std::enable_if_t<!std::is_same_v<std::decay_t<F>, TaskRef>>>
  TaskRef(F&& f) noexcept  // NOLINT: converts from any callable, like std::function
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* o, int i) { (*static_cast<std::remove_reference_t<F>*>(o))(i); }) {}
  void operator()(int i) const { call_(object_, i); }

 private:
  void* object_;
  void (*call_)(void*, int);
};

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
  void parallel_for(int count, TaskRef task);

  /// Runs task(0) once on every thread of the pool, the caller's included (to set up each
  /// thread's own memory); returns when all are done. The first exception is rethrown.
  void on_each_thread(TaskRef task);

 private:
  void work();
  void run_task(int i);  ///< task(i), its exception kept, its end counted
  /// A thread's part of the call of that generation: one run (each), or its indices until
  /// none are left.
  void take_share(bool each, unsigned generation);
  /// Hands task to the workers (count indices, or with each one share per thread), takes part,
  /// waits for all and rethrows the first exception. Called with call_mutex_ held.
  void run(const TaskRef& task, int count, bool each);
  void shut_down();  ///< stops and joins the workers

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  // one parallel_for at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const TaskRef* task_ = nullptr;
  int count_ = 0, next_ = 0, finished_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
  bool each_ = false;  ///< the current call is on_each_thread's
  std::exception_ptr error_;
};

}  // namespace layerscan
