#pragma once
// Robot failures (world file `failures`, README): when each robot fails and when it is repaired,
// drawn from the run's seed at construction and on each repair, so lockstep runs stay exact.
#include <cstdint>
#include <vector>

#include "arena/core/rng.h"
#include "arena/core/world_def.h"

namespace arena {

class FailureClock {
 public:
  FailureClock(const FailuresDef& def, int robots, double tick_s, uint64_t seed);

  /// The robots that fail and those repaired at `tick`; called once per tick, ticks ascending.
  void Due(int64_t tick, std::vector<int>& fail, std::vector<int>& repair);

  /// Whether robot i is failed after the last Due().
  bool failed(int i) const { return robots_[i].failed; }

 private:
  static constexpr int64_t kNever = INT64_MAX;
  struct Robot {
    std::vector<int64_t> scheduled;  // ascending ticks of scheduled failures
    size_t next_scheduled = 0;
    int64_t next_random = kNever;  // tick of the next random failure
    int64_t repair = kNever;       // tick it is repaired, while failed
    bool failed = false;
  };
  int64_t TicksOf(double s) const;
  int64_t DrawRandomAfter(int i, int64_t tick);
  int64_t NextEvent(const Robot& r) const;

  FailuresDef def_;
  double tick_s_;
  std::vector<Robot> robots_;
  std::vector<Rng> rng_;  // robot i's random failures
  int64_t next_event_ = kNever;
};

}  // namespace arena
