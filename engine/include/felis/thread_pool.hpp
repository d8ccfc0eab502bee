// A small pool of worker threads for the optimisers' parallel evaluations. Waits spin briefly and
// then block, so a busy machine (the UI, a compiler, other jobs) never stalls a run the way
// spinning barriers do. Work goes out as task indices; which thread runs which index never matters
// to a result, because each task writes only its own outputs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace felis {

class ThreadPool {
 public:
  // threads ≥ 1 in all, the calling thread included; 0 means all cores.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs task(i) for every i in [0, count) on the pool and the caller; returns when all are done.
  // Calls from several threads at once are served one after another. task must not throw.
  void parallel_for(int count, const std::function<void(int)>& task);

 private:
  void worker_loop();
  void run_tasks(const std::function<void(int)>& task, int count);

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  // one parallel_for at a time
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> next_{0};
  std::atomic<int> remaining_{0};
  std::atomic<int> active_{0};
  const std::function<void(int)>* task_ = nullptr;  // guarded by mutex_
  int count_ = 0;                                   // guarded by mutex_
  bool stop_ = false;                               // guarded by mutex_
};

// Number of threads actually used for a requested count (0 → hardware concurrency).
int resolve_threads(int requested);

// The most scratch memory the evaluations running at once may hold together: 1 GiB. A thread's
// scratch grows with the trajectory's steps (the PSO's input table is 240 MB at T/dt = 10⁶), so
// many threads on a long trajectory run as fewer threads instead (16 threads took 3.9 GB). A result
// never depends on the number of threads.
inline constexpr std::size_t kMaxScratchBytes = std::size_t{1} << 30;

// The most of `wanted` threads whose scratch of `bytes_each` each fits in kMaxScratchBytes; ≥ 1.
int threads_within_scratch(int wanted, std::size_t bytes_each);

}  // namespace felis
