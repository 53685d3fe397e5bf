#pragma once
// The radio model of the crumb channel (world file `radio`, README): which robots receive an
// announced datagram, and when. It works on the lockstep announcements (PROTOCOL.md section 10),
// where the server already decides per tick which datagrams each controller applies: with the
// model on, each robot's `crumbs_due` lists only the datagrams that reach it, so controllers need
// no change. Each draw is a pure function of (seed, datagram id, receiver), independent of the
// order in which demands arrive, so lockstep runs stay exact.
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "arena/core/geometry.h"
#include "arena/core/world_def.h"
#include "arena/protocol/crumbs.h"

namespace arena::net {

/// Counters for the metrics: one per (datagram, receiver other than its sender).
struct RadioStats {
  uint64_t offered = 0;       ///< datagram-receiver pairs
  uint64_t out_of_range = 0;  ///< missed: farther than range_m from the sender at the send time
  uint64_t lost = 0;          ///< missed: the loss draw
  uint64_t delivered = 0;     ///< listed in the receiver's crumbs_due
};

class RadioModel {
 public:
  RadioModel(RadioDef def, uint64_t seed, int robots);

  bool on() const { return def_.on(); }

  /// Whether `receiver`, at `to`, hears datagram `id` sent from `from` (the sender always hears
  /// itself); counts the outcome.
  bool Hears(const protocol::DatagramId& id, int receiver, const Vec2& from, const Vec2& to);

  /// Schedules the datagrams that became due on `tick` (canonical order, sent on tick - 1 from
  /// `positions`, the robots' true positions then) to each receiver, latency_ticks later.
  void Send(int64_t tick, std::span<const protocol::DatagramId> ids, std::span<const Vec2> positions);

  /// Makes the datagrams scheduled for `tick` each robot's due list.
  void Deliver(int64_t tick);

  /// What robot applies on the tick of the last Deliver, in canonical order.
  std::span<const protocol::DatagramId> due(int robot) const { return due_[robot]; }

  const RadioStats& stats() const { return stats_; }

 private:
  RadioDef def_;
  uint64_t seed_;
  std::vector<std::map<int64_t, std::vector<protocol::DatagramId>>> scheduled_;  // per robot: tick -> ids
  std::vector<std::vector<protocol::DatagramId>> due_;
  RadioStats stats_;
};

}  // namespace arena::net
