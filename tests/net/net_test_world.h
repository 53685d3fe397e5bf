#pragma once
// A small room world for the server's unit tests, written inline so a test reads as a spec.
#include <string>

#include "arena/core/world_def.h"

namespace arena::testing {

// 20 m x 10 m room with walls all round, home on the left and goal on the right
inline WorldDef NetRoom(
    int robots, const std::string& sensors = "[position, compass, odometry, sonar, laser, regions, landmarks]") {
  const std::string text = R"(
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
robots:
  count: )" + std::to_string(robots) +
                           "\n  sensors: " + sensors + "\n";
  return ParseWorld(text, ".");
}

}  // namespace arena::testing
