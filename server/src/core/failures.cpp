#include "failures.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace arena {

namespace {
// generator streams of the failures, apart from placement (0) and the robots' noise (1..count)
constexpr uint64_t kScheduleStream = uint64_t(1) << 40;
}  // namespace

FailureClock::FailureClock(const FailuresDef& def, int robots, double tick_s, uint64_t seed)
    : def_(def), tick_s_(tick_s), robots_(robots) {
  Rng draw(seed, kScheduleStream);
  std::vector<int> ids(robots);
  for (const FailureEventDef& e : def_.schedule) {
    if (!e.robots.empty()) {
      for (int id : e.robots) robots_[id].scheduled.push_back(TicksOf(e.time_s));
      continue;
    }
    // round(fraction * count) distinct robots, a partial Fisher-Yates shuffle
    std::iota(ids.begin(), ids.end(), 0);
    const int k = int(std::lround(e.fraction * robots));
    for (int j = 0; j < k; ++j) {
      std::swap(ids[j], ids[j + int(draw.Uniform() * (robots - j))]);
      robots_[ids[j]].scheduled.push_back(TicksOf(e.time_s + draw.Uniform() * e.spread_s));
    }
  }
  for (int i = 0; i < robots; ++i) {
    std::ranges::sort(robots_[i].scheduled);
    rng_.emplace_back(seed, kScheduleStream + 1 + uint64_t(i));
    if (def_.mean_time_to_failure_s > 0) robots_[i].next_random = DrawRandomAfter(i, 0);
    next_event_ = std::min(next_event_, NextEvent(robots_[i]));
  }
}

int64_t FailureClock::TicksOf(double s) const { return std::max<int64_t>(0, int64_t(std::ceil(s / tick_s_ - 1e-9))); }

int64_t FailureClock::DrawRandomAfter(int i, int64_t tick) {
  // exponential time to failure; at least one tick of work after a repair
  const double s = -def_.mean_time_to_failure_s * std::log1p(-rng_[i].Uniform());
  return tick + std::max<int64_t>(tick > 0 ? 1 : 0, TicksOf(s));
}

int64_t FailureClock::NextEvent(const Robot& r) const {
  if (r.failed) return r.repair;
  int64_t next = r.next_random;
  if (r.next_scheduled < r.scheduled.size()) next = std::min(next, r.scheduled[r.next_scheduled]);
  return next;
}

void FailureClock::Due(int64_t tick, std::vector<int>& fail, std::vector<int>& repair) {
  fail.clear();
  repair.clear();
  if (tick < next_event_) return;
  next_event_ = kNever;
  for (int i = 0; i < int(robots_.size()); ++i) {
    Robot& r = robots_[i];
    if (r.failed && r.repair <= tick) {
      r.failed = false;
      r.repair = kNever;
      repair.push_back(i);
      // scheduled failures that fell while the robot was failed are absorbed
      while (r.next_scheduled < r.scheduled.size() && r.scheduled[r.next_scheduled] < tick) ++r.next_scheduled;
      if (def_.mean_time_to_failure_s > 0) r.next_random = DrawRandomAfter(i, tick);
    }
    bool due = !r.failed && r.next_random <= tick;
    while (r.next_scheduled < r.scheduled.size() && r.scheduled[r.next_scheduled] <= tick) {
      due = due || !r.failed;
      ++r.next_scheduled;
    }
    if (due) {
      r.failed = true;
      r.next_random = kNever;
      r.repair = def_.repair_after_s > 0 ? tick + std::max<int64_t>(1, TicksOf(def_.repair_after_s)) : kNever;
      fail.push_back(i);
    }
    next_event_ = std::min(next_event_, NextEvent(r));
  }
}

}  // namespace arena
