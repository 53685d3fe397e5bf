#pragma once
// The paper's three controllers (section 5.1, Figure 2), composed from the basis behaviours:
//   Random:   RandomWalk alone.
//   Directed: FollowHeading + SteerToAvoid + Frustration, toward the goal zone's centre
//             (home when loaded) from the landmark sensor; no position estimate needed.
//   Ant:      as Directed, but the desired heading is the circular mean of the global
//             crumbs near the position estimate (its opposite when loaded); none: RandomWalk.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "arena/protocol/messages.h"
#include "behaviours.h"
#include "crumbs.h"

namespace arena::controllers {

enum class Kind { kRandom, kDirected, kAnt };

/// Parses "random", "directed" or "ant"; throws std::invalid_argument.
Kind ParseKind(const std::string& name);

struct AntParams {
  double crumb_interval_s = 0.5;  ///< drop a crumb this often (ours: the paper says "regular intervals")
  double radius_m = 2.0;          ///< crumbs within this of the position estimate count (ours)
  double lifetime_s = 20.0;       ///< a crumb lives this long on the global list (the paper's 20 s)
  /// the lifetime counts from the crumb's arrival on the global list (the paper: it "stays on
  /// the global crumb list"), or, with this set, from when it was dropped (its timestamp)
  bool lifetime_from_drop = false;
  /// an announcement carries the crumbs of the last this many seconds of path (ours: so that the
  /// copies a lockstep demand carries fit in one 64 KB line; 300 s = 600 crumbs at 0.5 s);
  /// 0: the complete private list, as the paper
  double announce_span_s = 300.0;
};

struct ControllerParams {
  MotionParams motion;
  FrustrationParams frustration;
  AntParams ant;
};

/// Time shares for the paper's Figure 7: RandomWalk split by why it ran.
struct ControllerStats {
  int64_t ticks = 0;
  int64_t random_walk_ticks = 0;  ///< all ticks in RandomWalk
  int64_t frustration_ticks = 0;  ///< ... because Frustration latched it
  int64_t no_crumb_ticks = 0;     ///< ... because no crumb was near (Ant)
  int64_t crumbs_dropped = 0;
  int64_t announcements = 0;     ///< private lists broadcast
  int64_t crumbs_announced = 0;  ///< crumbs in them
  int64_t crumbs_received = 0;
};

class Controller {
 public:
  Controller(Kind kind, const ControllerParams& params, uint64_t seed);

  struct Output {
    Command command;
    std::vector<protocol::Crumb> announce;  ///< the private list to broadcast now, if any
  };

  /// One step: apply the crumbs received for this tick, then decide.
  Output Step(const protocol::Sensor& s, const std::vector<protocol::CrumbDatagram>& received);

  const ControllerStats& stats() const { return stats_; }
  /// The statistics as report values (fractions of ticks and counts).
  std::map<std::string, double> Report() const;
  size_t global_crumbs() const { return global_.size(); }

 private:
  Kind kind_;
  ControllerParams p_;
  RandomWalk random_walk_;
  FollowHeading follow_;
  SteerToAvoid avoid_;
  Frustration frustration_;
  GlobalCrumbs global_;
  std::vector<protocol::Crumb> private_;
  std::optional<double> last_drop_s_;
  std::optional<bool> was_loaded_;
  bool walking_ = false;  // RandomWalk had control last tick
  ControllerStats stats_;
};

}  // namespace arena::controllers
