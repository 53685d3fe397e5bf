#include "map_events.h"

#include <algorithm>
#include <cmath>

namespace arena {

MapEventQueue::MapEventQueue(std::vector<MapEventDef> events, double tick_s) {
  for (MapEventDef& e : events)
    pending_.push_back({std::max<int64_t>(0, int64_t(std::ceil(e.time_s / tick_s - 1e-9))), std::move(e)});
  std::ranges::stable_sort(pending_, {}, &Pending::tick);
}

CellRect MapEventQueue::CellsOf(const OccupancyGrid& grid, const Rect& rect) {
  // cell x's centre origin + (x + 0.5) res lies in [min, max) for x in [ceil(lo - 0.5), ceil(hi - 0.5))
  auto first = [&](double m, double origin) { return int(std::ceil((m - origin) / grid.resolution_m - 0.5)); };
  CellRect c{first(rect.min_m.x(), grid.origin_m.x()), first(rect.min_m.y(), grid.origin_m.y()),
             first(rect.max_m.x(), grid.origin_m.x()), first(rect.max_m.y(), grid.origin_m.y())};
  c.x0 = std::clamp(c.x0, 0, grid.width);
  c.x1 = std::clamp(c.x1, c.x0, grid.width);
  c.y0 = std::clamp(c.y0, 0, grid.height);
  c.y1 = std::clamp(c.y1, c.y0, grid.height);
  return c;
}

bool MapEventQueue::Apply(int64_t tick, OccupancyGrid& grid, const std::function<bool(const CellRect&)>& in_way) {
  bool changed = false;
  for (auto it = pending_.begin(); it != pending_.end() && it->tick <= tick;) {
    const CellRect c = CellsOf(grid, it->event.rect);
    if (it->event.occupied && in_way(c)) {
      ++it;  // waits for the robots to leave
      continue;
    }
    for (int y = c.y0; y < c.y1; ++y)
      for (int x = c.x0; x < c.x1; ++x) {
        uint8_t& cell = grid.cells[size_t(y) * grid.width + x];
        changed = changed || cell != uint8_t(it->event.occupied);
        cell = uint8_t(it->event.occupied);
      }
    it = pending_.erase(it);
  }
  return changed;
}

}  // namespace arena
