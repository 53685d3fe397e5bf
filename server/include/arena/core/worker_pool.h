#pragma once
// A fixed pool of threads that run one function on every part of a job, the caller's thread
// taking part 0. Own code rather than oneTBB: the job is one split of the robots per tick, the
// pool must sleep (futex) between ticks on a machine shared with other processes instead of
// spinning, and the part a thread runs must be fixed (bench/README.md).
#include <atomic>
#include <cstdint>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

namespace arena {

class WorkerPool {
 public:
  /// `threads` in all, the caller's included (1: no extra thread).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  /// Calls fn(part) for every part in [0, threads()), part 0 on the calling thread, and
  /// returns when all have returned; rethrows the first part's exception, if any.
  template <typename F>
  void Run(F&& fn) {
    RunParts([](void* f, int part) { (*static_cast<std::remove_reference_t<F>*>(f))(part); }, &fn);
  }

 private:
  void RunParts(void (*call)(void*, int), void* fn);
  void Work(int part);

  std::vector<std::thread> workers_;
  std::vector<std::exception_ptr> errors_;
  std::atomic<uint32_t> generation_{0};  // bumped once per job: the workers wait on it
  std::atomic<int> pending_{0};          // parts still running on workers
  std::atomic<bool> stop_{false};
  void (*call_)(void*, int) = nullptr;
  void* fn_ = nullptr;
};

}  // namespace arena
