#pragma once
// The four basis behaviours of the paper (section 5.1), each a small unit that turns the
// latest sensor readings into a (speed, turn rate) command. Time is simulated time from the
// sensor messages, so lockstep runs repeat exactly.
#include <array>
#include <cmath>
#include <optional>

#include "arena/core/rng.h"
#include "arena/protocol/constants.h"

namespace arena::controllers {

struct Command {
  double speed_mps = 0.0;
  double turn_rate_radps = 0.0;
};

/// Wraps an angle into (-pi, pi].
double Wrap(double a);

/// What the behaviours read: the parts of a sensor message they use.
struct Percept {
  double time_s = 0.0;
  double heading_rad = 0.0;                             ///< compass
  double speed_mps = 0.0;                               ///< measured forward speed
  std::array<double, protocol::kSonarBeams> sonar_m{};  ///< at protocol::kSonarAnglesDeg
};

struct MotionParams {
  double cruise_speed_mps = 4.0;        ///< forward speed when the way is clear
  double max_turn_radps = 5.0;          ///< fastest turn the behaviours ask for
  double heading_tolerance_rad = 0.25;  ///< FollowHeading: turn in place above this error
  double heading_gain = 3.0;            ///< FollowHeading: turn rate per radian of error
  double obstacle_near_m = 1.0;         ///< RandomWalk: an obstacle this close in front is "nearby"
  double avoid_range_m = 1.5;           ///< SteerToAvoid: obstacles within this on a side steer away
  double side_range_m = 0.7;            ///< SteerToAvoid: the +-90 deg beams' range for "to the side"
  double stop_range_m = 0.8;            ///< SteerToAvoid: stop for an obstacle this close in front
  double avoid_turn_radps = 2.5;        ///< SteerToAvoid: turn rate away from an obstacle
  double avoid_speed_fraction = 0.5;    ///< SteerToAvoid: steer at this fraction of cruise speed
  bool steer_stop = false;              ///< SteerToAvoid: stop while steering (the paper's words, 5.1)
};

/// RandomWalk: if there is an obstacle nearby, turn (in place) to a random heading;
/// otherwise move forward.
class RandomWalk {
 public:
  RandomWalk(const MotionParams& params, uint64_t seed) : p_(params), rng_(seed, 0x52574b) {}
  Command Step(const Percept& s);
  /// Forgets the heading it was turning to (when another behaviour had control).
  void Reset() { target_.reset(); }

 private:
  const MotionParams& p_;
  Rng rng_;
  std::optional<double> target_;  // random heading being turned to
};

/// FollowHeading: turn towards the desired heading until the error is small, then move
/// straight forward (with a small proportional correction).
class FollowHeading {
 public:
  explicit FollowHeading(const MotionParams& params) : p_(params) {}
  Command Step(const Percept& s, double desired_heading_rad) const;

 private:
  const MotionParams& p_;
};

/// SteerToAvoid: obstacle to the left, steer right; to the right, steer left; close in
/// front, stop. Modifies the command of the behaviour below it.
class SteerToAvoid {
 public:
  explicit SteerToAvoid(const MotionParams& params) : p_(params) {}
  Command Apply(const Percept& s, Command c) const;

 private:
  const MotionParams& p_;
};

struct FrustrationParams {
  double slow_speed_mps = 0.15;  ///< "very low" speed
  double patience_s = 1.0;       ///< how long slow counts as stuck ("a short time")
  double latch_s = 3.0;          ///< RandomWalk for this long (the paper's 3 seconds)
};

/// Frustration: monitors the speed; when it has been very low for a short time, latches
/// RandomWalk for 3 seconds.
class Frustration {
 public:
  explicit Frustration(const FrustrationParams& params) : p_(params) {}
  /// Feeds one reading; returns true while RandomWalk is latched.
  bool Update(double time_s, double speed_mps);
  bool latched(double time_s) const { return latched_until_ && time_s < *latched_until_; }

 private:
  const FrustrationParams& p_;
  std::optional<double> slow_since_;
  std::optional<double> latched_until_;
};

}  // namespace arena::controllers
