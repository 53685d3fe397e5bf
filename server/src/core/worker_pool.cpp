#include "arena/core/worker_pool.h"

#include <algorithm>
#include <utility>

namespace arena {

WorkerPool::WorkerPool(int threads) : errors_(std::max(threads, 1)) {
  for (int part = 1; part < threads; ++part) workers_.emplace_back([this, part] { Work(part); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::Work(int part) {
  uint32_t seen = 0;
  while (true) {
    generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load()) return;
    try {
      call_(fn_, part);
    } catch (...) {
      errors_[part] = std::current_exception();
    }
    // the caller waits for every part before it starts another job, so no job is missed
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

void WorkerPool::RunParts(void (*call)(void*, int), void* fn) {
  call_ = call;
  fn_ = fn;
  pending_.store(int(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  try {
    call(fn, 0);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  for (int left; (left = pending_.load(std::memory_order_acquire)) != 0;) pending_.wait(left);
  std::exception_ptr first;
  for (std::exception_ptr& e : errors_)
    if (e && !first)
      first = std::exchange(e, nullptr);
    else
      e = nullptr;
  if (first) std::rethrow_exception(first);
}

}  // namespace arena
