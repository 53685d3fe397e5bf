#pragma once
// What one tick of a run looks like from outside: every robot's true pose, estimate, flags and
// demand, the crumbs alive and the task's totals. The viewer streams it, the recorder writes it,
// replay reads it back, and the renderer draws it; it holds no Box2D or generator state.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "arena/core/canvas.h"
#include "arena/core/geometry.h"

namespace arena {

class World;

struct RobotSnapshot {
  Vec2 position_m = Vec2::Zero();  ///< true position
  double angle_rad = 0.0;          ///< true heading
  Vec2 estimate_m = Vec2::Zero();  ///< position sensor's reading (true position plus noise)
  double estimate_rad = 0.0;       ///< compass reading
  double demand_speed_mps = 0.0;
  double demand_turn_radps = 0.0;
  bool loaded = false;
  bool stalled = false;
  bool broken = false;
  int deliveries = 0;
  friend bool operator==(const RobotSnapshot&, const RobotSnapshot&) = default;
};

struct Snapshot {
  int64_t tick = 0;
  double time_s = 0.0;
  std::vector<RobotSnapshot> robots;
  std::vector<CrumbMark> crumbs;  ///< crumbs alive, oldest first
  int deliveries = 0;
  std::optional<double> first_goal_s;
  std::optional<int> first_goal_robot;
};

/// Bits of a robot's flags as recordings and viewer frames write them.
inline constexpr int kRobotLoaded = 1, kRobotStalled = 2, kRobotBroken = 4;
inline int RobotFlags(const RobotSnapshot& r) {
  return (r.loaded ? kRobotLoaded : 0) | (r.stalled ? kRobotStalled : 0) | (r.broken ? kRobotBroken : 0);
}

/// The world's state after its last tick, with the crumbs alive now.
Snapshot TakeSnapshot(const World& world, std::span<const CrumbMark> crumbs);

inline bool operator==(const CrumbMark& a, const CrumbMark& b) {
  return a.position_m == b.position_m && a.heading_rad == b.heading_rad;
}

}  // namespace arena
