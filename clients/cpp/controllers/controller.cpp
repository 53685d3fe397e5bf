#include "controller.h"

#include <algorithm>
#include <numbers>
#include <stdexcept>

namespace arena::controllers {

Kind ParseKind(const std::string& name) {
  if (name == "random") return Kind::kRandom;
  if (name == "directed") return Kind::kDirected;
  if (name == "ant") return Kind::kAnt;
  throw std::invalid_argument("unknown controller type '" + name + "' (random, directed, ant)");
}

Controller::Controller(Kind kind, const ControllerParams& params, uint64_t seed)
    : kind_(kind),
      p_(params),
      random_walk_(p_.motion, seed),
      follow_(p_.motion),
      avoid_(p_.motion),
      frustration_(p_.frustration),
      global_(p_.ant.lifetime_s, p_.ant.lifetime_from_drop) {}

Controller::Output Controller::Step(const protocol::Sensor& s, const std::vector<protocol::CrumbDatagram>& received) {
  Output out;
  Percept percept;
  percept.time_s = s.time_s;
  percept.heading_rad = s.heading_rad.value_or(0.0);
  percept.speed_mps = s.speed_mps.value_or(0.0);
  if (s.sonar_m)
    percept.sonar_m = *s.sonar_m;
  else
    percept.sonar_m.fill(protocol::kSonarMaxRange_m);
  ++stats_.ticks;

  if (kind_ == Kind::kAnt) {
    // every robot, the sender included, adds announced crumbs to its global list
    for (const auto& d : received) {
      global_.Add(d.crumbs, s.time_s);
      stats_.crumbs_received += int64_t(d.crumbs.size());
    }
    global_.Expire(s.time_s);
    const double x = s.position_m ? (*s.position_m)[0] : 0.0, y = s.position_m ? (*s.position_m)[1] : 0.0;
    // crumb dropping at regular intervals; crumbs always point goal-ward, so those dropped on
    // the way home are stored reversed (followers reverse them again when loaded). The trip a
    // crumb belongs to is the one that ends on this tick when the loaded flag flips.
    const bool homeward = was_loaded_.value_or(s.loaded);
    if (!last_drop_s_ || s.time_s - *last_drop_s_ >= p_.ant.crumb_interval_s - 1e-9) {
      const double heading = homeward ? Wrap(percept.heading_rad + std::numbers::pi) : percept.heading_rad;
      private_.push_back({x, y, heading, s.time_s});
      last_drop_s_ = s.time_s;
      ++stats_.crumbs_dropped;
    }
    // on reaching the goal (loaded turns on) or home (loaded turns off): announce and clear
    if (was_loaded_ && *was_loaded_ != s.loaded && !private_.empty()) {
      if (p_.ant.announce_span_s > 0) {  // the crumbs dropped within the span before now
        const double oldest = s.time_s - p_.ant.announce_span_s + 1e-6;
        private_.erase(private_.begin(),
                       std::find_if(private_.begin(), private_.end(),
                                    [oldest](const protocol::Crumb& c) { return c.time_s > oldest; }));
      }
      out.announce = std::move(private_);
      private_.clear();
      ++stats_.announcements;
      stats_.crumbs_announced += int64_t(out.announce.size());
    }
  }
  was_loaded_ = s.loaded;

  // which behaviour has control
  bool walk = kind_ == Kind::kRandom;
  bool frustrated = false;
  std::optional<double> desired;
  if (!walk) {
    frustrated = frustration_.Update(s.time_s, percept.speed_mps);
    if (kind_ == Kind::kDirected) {
      const auto bearing = s.loaded ? s.home_bearing_rad : s.goal_bearing_rad;
      if (bearing) desired = Wrap(percept.heading_rad + *bearing);
    } else if (s.position_m) {
      if (auto mean = global_.MeanHeadingNear((*s.position_m)[0], (*s.position_m)[1], p_.ant.radius_m))
        desired = s.loaded ? Wrap(*mean + std::numbers::pi) : *mean;
    }
    walk = frustrated || !desired;
  }
  if (walk) {
    if (!walking_) random_walk_.Reset();
    out.command = random_walk_.Step(percept);
    ++stats_.random_walk_ticks;
    if (frustrated)
      ++stats_.frustration_ticks;
    else if (kind_ == Kind::kAnt)
      ++stats_.no_crumb_ticks;
  } else {
    out.command = avoid_.Apply(percept, follow_.Step(percept, *desired));
  }
  walking_ = walk;
  return out;
}

std::map<std::string, double> Controller::Report() const {
  const double ticks = std::max<int64_t>(1, stats_.ticks);
  return {{"ticks", double(stats_.ticks)},
          {"random_walk_fraction", stats_.random_walk_ticks / ticks},
          {"random_walk_frustration_fraction", stats_.frustration_ticks / ticks},
          {"random_walk_no_crumbs_fraction", stats_.no_crumb_ticks / ticks},
          {"crumbs_dropped", double(stats_.crumbs_dropped)},
          {"announcements", double(stats_.announcements)},
          {"crumbs_announced", double(stats_.crumbs_announced)},
          {"crumbs_received", double(stats_.crumbs_received)},
          {"global_crumbs", double(global_.size())}};
}

}  // namespace arena::controllers
