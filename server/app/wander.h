#pragma once
// An in-process sonar wanderer: the load of the core demo and benchmark (the paper's
// controllers run as separate processes over the socket protocol; this one exists so the
// core can be exercised and timed alone).
#include <algorithm>

#include "arena/core/rng.h"
#include "arena/core/sensors.h"

namespace arena {

/// Drives forward, turning away from the nearer side when the front sonar sees an obstacle.
inline void Wander(const SensorReading& s, Rng& rng, double max_speed_mps, double& speed, double& turn) {
  const double front = std::min({s.sonar_m[2], s.sonar_m[3], s.sonar_m[4]});
  const double left = std::min(s.sonar_m[5], s.sonar_m[6]), right = std::min(s.sonar_m[0], s.sonar_m[1]);
  if (front < 1.0) {
    speed = 0.0;
    turn = left > right ? 1.5 : -1.5;
  } else {
    speed = max_speed_mps;
    turn = rng.Uniform(-0.3, 0.3) + (left < 1.0 ? -0.8 : 0.0) + (right < 1.0 ? 0.8 : 0.0);
  }
}

}  // namespace arena
