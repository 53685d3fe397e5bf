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

/// A 60 m x 30 m hall with pillars (1 m cells) whose home zone is all of it, then `rest`: the
/// other zones and the robots section, e.g. "robots:\n  count: 150\n".
inline WorldDef Hall(const std::string& rest) {
  std::string text = "map:\n  ascii: |\n";
  for (int y = 0; y < 30; ++y) {
    std::string row(60, '.');
    for (int x = 0; x < 60; ++x)
      if (x == 0 || y == 0 || x == 59 || y == 29 || (x % 10 == 5 && y % 8 == 4)) row[x] = '#';
    text += "    " + row + "\n";
  }
  text += "  resolution_m: 1.0\nzones:\n  - {name: home, min_m: [1, 1], max_m: [59, 29]}\n";
  return ParseWorld(text + rest, ".");
}

}  // namespace arena::testing
