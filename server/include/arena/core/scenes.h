#pragma once
// Worlds shared by the benchmarks, arena-bench and arena-net-bench (Box2D's shared/benchmarks.h idea).
#include <cstdint>

#include "arena/core/world_def.h"

namespace arena {

/// A world whose map is `base` tiled and cropped so that `map_robots` robots (0: `robots`)
/// have the robot density of `base_robots` robots in `base` (the easy map with 20 robots, for
/// the benchmark), with `robots` robots in it; robots start at random non-overlapping free
/// poses drawn from `seed`, home and goal zones sit in the bottom-left and top-right corners.
WorldDef ScaledWorld(const OccupancyGrid& base, int robots, int base_robots, uint64_t seed, int map_robots = 0);

}  // namespace arena
