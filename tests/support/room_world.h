#pragma once
// The 20 m x 10 m walled room of the unit tests: home on the left, goal on the right, a middle
// zone between them. Written inline so that a test reads as a spec.
#include <string>

#include "arena/core/world_def.h"

namespace arena::testing {

inline constexpr const char* kEverySensor = "[position, compass, odometry, sonar, laser, regions, landmarks]";

/// The room with `robots` as the body of its robots section (e.g. "count: 3" or "poses: [[2, 5, 0]]"),
/// these sensors, and `extra` world-file sections after it.
inline WorldDef Room(const std::string& robots, const std::string& extra = "",
                     const std::string& sensors = kEverySensor) {
  return ParseWorld(R"(
map:
  ascii: |
    ####################
    #..................#
    #..................#
    #..................#
    #..................#
    #..................#
    #..................#
    #..................#
    #..................#
    ####################
  resolution_m: 1.0
zones:
  - {name: home, min_m: [1, 1], max_m: [5, 9]}
  - {name: goal, min_m: [15, 1], max_m: [19, 9]}
  - {name: middle, min_m: [8, 1], max_m: [12, 9]}
robots:
  sensors: )" + sensors +
                        "\n  " + robots + "\n" + extra,
                    ".");
}

}  // namespace arena::testing
