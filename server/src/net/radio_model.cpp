#include "radio_model.h"

#include <algorithm>

#include "arena/core/rng.h"

namespace arena::net {

RadioModel::RadioModel(RadioDef def, uint64_t seed, int robots)
    : def_(def), seed_(seed), scheduled_(robots), due_(robots) {}

bool RadioModel::Hears(const protocol::DatagramId& id, int receiver, const Vec2& from, const Vec2& to) {
  if (receiver == id.sender) return true;  // a robot's own announcement does not cross the radio
  ++stats_.offered;
  if (def_.range_m > 0 && (to - from).norm() > def_.range_m) {
    ++stats_.out_of_range;
    return false;
  }
  if (def_.loss > 0) {
    // a generator of its own per (datagram, receiver): the outcome does not depend on draw order
    uint64_t key = (uint64_t(uint32_t(id.sender)) << 32 | id.seq) ^ 0x5AD10C0DE5EEDull;
    key = SplitMix64(key) ^ uint64_t(receiver);
    Rng draw(seed_, SplitMix64(key));
    if (draw.Uniform() < def_.loss) {
      ++stats_.lost;
      return false;
    }
  }
  ++stats_.delivered;
  return true;
}

void RadioModel::Send(int64_t tick, std::span<const protocol::DatagramId> ids, std::span<const Vec2> positions) {
  const int robots = int(scheduled_.size());
  for (const auto& id : ids) {
    if (id.sender < 0 || id.sender >= robots) continue;
    for (int r = 0; r < robots; ++r)
      if (Hears(id, r, positions[id.sender], positions[r]))
        scheduled_[r][id.sender == r ? tick : tick + def_.latency_ticks].push_back(id);
  }
}

void RadioModel::Deliver(int64_t tick) {
  for (size_t r = 0; r < scheduled_.size(); ++r) {
    auto& pending = scheduled_[r];
    due_[r].clear();
    while (!pending.empty() && pending.begin()->first <= tick) {
      due_[r].insert(due_[r].end(), pending.begin()->second.begin(), pending.begin()->second.end());
      pending.erase(pending.begin());
    }
    std::ranges::sort(due_[r]);  // canonical order (PROTOCOL.md section 10, rule 2)
  }
}

}  // namespace arena::net
