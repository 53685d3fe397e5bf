#pragma once
// Timed map changes (world file `map_events`, README): rectangles of cells that become occupied
// or free. A closing event waits while a robot is in the way (no robot is ever caught inside).
#include <cstdint>
#include <functional>
#include <vector>

#include "arena/core/world_def.h"

namespace arena {

class MapEventQueue {
 public:
  MapEventQueue(std::vector<MapEventDef> events, double tick_s);

  /// Applies to `grid` the events due by `tick` (in time order, then file order) whose cells
  /// `in_way` does not report blocked; returns whether any cell changed.
  bool Apply(int64_t tick, OccupancyGrid& grid, const std::function<bool(const CellRect&)>& in_way);

  /// The cells an event covers: those whose centres lie in its rectangle.
  static CellRect CellsOf(const OccupancyGrid& grid, const Rect& rect);

  /// Events not yet applied.
  size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    int64_t tick;
    MapEventDef event;
  };
  std::vector<Pending> pending_;  // time order, then file order
};

}  // namespace arena
