#pragma once
// What a robot senses each tick: the paper's Table 1, plus the landmark sensor of section 5.1.
#include <array>
#include <cstdint>
#include <vector>

#include "arena/core/geometry.h"
#include "arena/protocol/constants.h"

namespace arena {

// the sensors' geometry and rates come from protocol/constants.json, as signed counts for the core's loops
inline constexpr int kSonarBeams = int(protocol::kSonarBeams);
/// Sonar beam angles relative to the heading, rad (Table 1: -90, -30, -15, 0, 15, 30, 90 deg).
inline constexpr std::array<double, kSonarBeams> kSonarAngles = protocol::kSonarAngles_rad;
inline constexpr double kSonarMin_m = protocol::kSonarMinRange_m;
inline constexpr double kSonarMax_m = protocol::kSonarMaxRange_m;
inline constexpr int kLaserBeams = int(protocol::kLaserBeams);  ///< -90 to +90 deg in 0.5 deg steps
inline constexpr double kLaserMax_m = protocol::kLaserMaxRange_m;
inline constexpr int kSlowSensorPeriod = protocol::kSlowSensorPeriod;  ///< laser and regions: 5 Hz
inline constexpr int kRegionCount = int(protocol::kRegionCount);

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
  std::vector<float> laser_m;  ///< kLaserBeams ranges, or empty if no laser
  std::array<bool, kRegionCount> regions{};
  double home_bearing_rad = 0.0;  ///< bearing to the home zone centre, relative to heading
  double goal_bearing_rad = 0.0;  ///< bearing to the goal zone centre, relative to heading
  bool laser_fresh = false;
  bool regions_fresh = false;
};

}  // namespace arena
