#include "behaviours.h"

#include <algorithm>
#include <numbers>

namespace arena::controllers {

double Wrap(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

namespace {
// the front fan: -30, -15, 0, 15, 30 degrees
double FrontRange(const Percept& s) { return *std::min_element(s.sonar_m.begin() + 1, s.sonar_m.end() - 1); }
}  // namespace

Command RandomWalk::Step(const Percept& s) {
  // an obstacle nearby: pick a random heading, unless already turning to one
  if (FrontRange(s) < p_.obstacle_near_m && !target_) target_ = rng_.Uniform(-std::numbers::pi, std::numbers::pi);
  if (target_) {
    const double error = Wrap(*target_ - s.heading_rad);
    if (std::abs(error) > p_.heading_tolerance_rad) return {0.0, std::copysign(p_.max_turn_radps, error)};
    target_.reset();
  }
  return {p_.cruise_speed_mps, 0.0};
}

Command FollowHeading::Step(const Percept& s, double desired_heading_rad) const {
  const double error = Wrap(desired_heading_rad - s.heading_rad);
  const double turn = std::clamp(p_.heading_gain * error, -p_.max_turn_radps, p_.max_turn_radps);
  if (std::abs(error) > p_.heading_tolerance_rad) return {0.0, turn};
  return {p_.cruise_speed_mps, turn};
}

Command SteerToAvoid::Apply(const Percept& s, Command c) const {
  const auto& r = s.sonar_m;
  const bool left = std::min(r[4], r[5]) < p_.avoid_range_m || r[6] < p_.side_range_m;
  const bool right = std::min(r[1], r[2]) < p_.avoid_range_m || r[0] < p_.side_range_m;
  // steering is turning while moving on: past the obstacle, FollowHeading turns back
  if (left || right) {
    const bool turn_right = left && (!right || std::min(r[4], r[5]) < std::min(r[1], r[2]));
    c.turn_rate_radps = (turn_right ? -1.0 : 1.0) * p_.avoid_turn_radps;
    c.speed_mps = p_.steer_stop ? 0.0 : std::max(c.speed_mps, p_.avoid_speed_fraction * p_.cruise_speed_mps);
  }
  if (r[3] < p_.stop_range_m) c.speed_mps = 0.0;
  return c;
}

bool Frustration::Update(double time_s, double speed_mps) {
  if (latched(time_s)) return true;
  if (latched_until_) {  // the latch just ran out: start watching afresh
    latched_until_.reset();
    slow_since_.reset();
  }
  if (std::abs(speed_mps) >= p_.slow_speed_mps) {
    slow_since_.reset();
    return false;
  }
  if (!slow_since_) slow_since_ = time_s;
  if (time_s - *slow_since_ >= p_.patience_s) {
    latched_until_ = time_s + p_.latch_s;
    slow_since_.reset();
    return true;
  }
  return false;
}

}  // namespace arena::controllers
