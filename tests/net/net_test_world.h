#pragma once
// The unit tests' room (tests/support/room_world.h) with a robot count.
#include <string>

#include "room_world.h"

namespace arena::testing {

inline WorldDef NetRoom(int robots, const std::string& sensors = kEverySensor) {
  return Room("count: " + std::to_string(robots), "", sensors);
}

}  // namespace arena::testing
