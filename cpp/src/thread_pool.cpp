// SPDX-License-Identifier: BSD-3-Clause
#include "thread_pool.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace layerscan {

ThreadPool::ThreadPool(int threads) {
  int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  n = std::max(n, 1);
  try {
    for (int i = 1; i < n; ++i) workers_.emplace_back([this] { work(); });
  } catch (const std::system_error& e) {  // the system refused a thread: none is left behind
    shut_down();
    throw std::runtime_error("num_threads: could not start " + std::to_string(n) + " threads (" +
                             e.what() + ")");
  }
}

ThreadPool::~ThreadPool() {
  shut_down();
}

void ThreadPool::shut_down() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
  workers_.clear();
}

void ThreadPool::run_task(int i) {
  // Called with mutex_ unlocked.
  try {
    (*task_)(i);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (++finished_ == count_) done_.notify_all();
}

void ThreadPool::take_share(bool each, unsigned generation) {
  if (each) {  // on_each_thread: this thread's one run (its call cannot end without it)
    run_task(0);
    return;
  }
  for (;;) {  // parallel_for: indices until none are left
    int i;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // A worker that woke for a call may get here only after that call has ended (its indices
      // all taken by the others) and the next one has begun: it takes nothing from that one.
      if (generation_ != generation || next_ >= count_) return;
      i = next_++;
    }
    run_task(i);
  }
}

void ThreadPool::work() {
  unsigned seen = 0;
  for (;;) {
    bool each;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      each = each_;
    }
    take_share(each, seen);
  }
}

void ThreadPool::run(const TaskRef& task, int count, bool each) {
  unsigned generation;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    count_ = count;
    next_ = 0;
    finished_ = 0;
    error_ = nullptr;
    each_ = each;
    generation = ++generation_;
  }
  wake_.notify_all();
  take_share(each, generation);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_ == count_; });
  task_ = nullptr;
  each_ = false;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void ThreadPool::on_each_thread(TaskRef task) {
  std::lock_guard<std::mutex> call(call_mutex_);
  if (workers_.empty()) {
    task(0);
    return;
  }
  run(task, size(), true);  // every worker runs it once, and the caller
}

void ThreadPool::parallel_for(int count, TaskRef task) {
  if (count <= 0) return;
  std::lock_guard<std::mutex> call(call_mutex_);
  if (workers_.empty() || count == 1) {
    for (int i = 0; i < count; ++i) task(i);
    return;
  }
  run(task, count, false);
}

}  // namespace layerscan
