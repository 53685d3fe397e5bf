#pragma once
// What a robot senses each tick: the paper's Table 1, plus the landmark sensor of section 5.1.
#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include "arena/core/geometry.h"

namespace arena {

inline constexpr int kSonarBeams = 7;
/// Sonar beam angles relative to the heading, rad (Table 1: -90, -30, -15, 0, 15, 30, 90 deg).
inline constexpr std::array<double, kSonarBeams> kSonarAngles = {
    -std::numbers::pi / 2, -std::numbers::pi / 6, -std::numbers::pi / 12, 0.0,
    std::numbers::pi / 12, std::numbers::pi / 6,  std::numbers::pi / 2};
inline constexpr double kSonarMin_m = 0.5;
inline constexpr double kSonarMax_m = 5.0;
inline constexpr int kLaserBeams = 361;  ///< -90 to +90 deg in 0.5 deg steps
inline constexpr double kLaserMax_m = 8.0;
inline constexpr int kSlowSensorPeriod = 2;  ///< laser and regions every other tick: 5 Hz
inline constexpr int kRegionCount = 8;

/// The latest readings of one robot. Fields of sensors the robot does not carry are left
/// at their defaults; `laser_fresh` and `regions_fresh` say which 5 Hz readings are new.
struct SensorReading {
  int64_t tick = 0;
  double time_s = 0.0;
  Vec2 position_m = Vec2::Zero();  ///< position estimate (true position plus noise)
  double heading_rad = 0.0;        ///< compass, (-pi, pi]
  double speed_mps = 0.0;          ///< forward speed over the last tick
  double turn_rate_radps = 0.0;    ///< rotation speed over the last tick
  std::array<double, kSonarBeams> sonar_m{};
  std::vector<float> laser_m;      ///< kLaserBeams ranges, or empty if no laser
  std::array<bool, kRegionCount> regions{};
  double home_bearing_rad = 0.0;   ///< bearing to the home zone centre, relative to heading
  double goal_bearing_rad = 0.0;   ///< bearing to the goal zone centre, relative to heading
  bool laser_fresh = false;
  bool regions_fresh = false;
};

}  // namespace arena
