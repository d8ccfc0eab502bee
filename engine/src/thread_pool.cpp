// Worker pool with spin-then-block waits (see thread_pool.hpp).
#include "felis/thread_pool.hpp"

#include <algorithm>

namespace felis {

namespace {

// About 20–50 µs of polling before a thread sleeps: longer than the gap between two PSO
// iterations, far shorter than anything a person would notice on a loaded machine.
constexpr int kSpinRounds = 2000;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : static_cast<int>(hardware);
}

int threads_within_scratch(int wanted, std::size_t bytes_each) {
  if (wanted <= 1 || bytes_each == 0) return std::max(1, wanted);
  const std::size_t fit = std::max<std::size_t>(1, kMaxScratchBytes / bytes_each);
  return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(wanted), fit));
}

ThreadPool::ThreadPool(int threads) {
  const int total = resolve_threads(threads);
  workers_.reserve(total - 1);
  for (int i = 1; i < total; ++i) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void ThreadPool::run_tasks(const std::function<void(int)>& task, int count) {
  for (int i = next_.fetch_add(1, std::memory_order_relaxed); i < count;
       i = next_.fetch_add(1, std::memory_order_relaxed)) {
    task(i);
    remaining_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::worker_loop() {
  std::uint64_t seen = 0;
  for (;;) {
    for (int spin = 0; spin < kSpinRounds && generation_.load(std::memory_order_acquire) == seen;
         ++spin) {
      relax();
    }
    const std::function<void(int)>* task = nullptr;
    int count = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_acquire);
      task = task_;
      count = count_;
      active_.fetch_add(1, std::memory_order_acq_rel);
    }
    if (task != nullptr) run_tasks(*task, count);
    if (active_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_all();
    }
  }
}

void ThreadPool::parallel_for(int count, const std::function<void(int)>& task) {
  if (count <= 0) return;
  std::lock_guard<std::mutex> call(call_mutex_);
  if (workers_.empty() || count == 1) {
    for (int i = 0; i < count; ++i) task(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    count_ = count;
    next_.store(0, std::memory_order_relaxed);
    remaining_.store(count, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  run_tasks(task, count);
  const auto finished = [&] {
    return remaining_.load(std::memory_order_acquire) == 0 &&
           active_.load(std::memory_order_acquire) == 0;
  };
  for (int spin = 0; spin < kSpinRounds && !finished(); ++spin) relax();
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, finished);
  task_ = nullptr;  // a worker that wakes late for this call finds nothing to do
}

}  // namespace felis
