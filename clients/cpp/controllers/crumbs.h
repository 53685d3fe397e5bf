#pragma once
// Crumb lists (paper, section 4): a private list of the robot's own recent poses, and a
// global list of crumbs announced by every robot, which evaporate after a lifetime.
#include <optional>
#include <span>
#include <vector>

#include "arena/protocol/crumbs.h"

namespace arena::controllers {

/// Circular mean of headings (radians): the direction of the sum of unit vectors;
/// std::nullopt when there are none or they cancel out.
std::optional<double> CircularMean(std::span<const double> headings_rad);

/// The global crumb list: crumbs live `lifetime_s` after they were received (or, from_drop,
/// after they were dropped: their own timestamp).
class GlobalCrumbs {
 public:
  explicit GlobalCrumbs(double lifetime_s, bool from_drop = false) : lifetime_s_(lifetime_s), from_drop_(from_drop) {}

  /// Adds received crumbs at simulated time `now_s`.
  void Add(std::span<const protocol::Crumb> crumbs, double now_s);

  /// Drops the crumbs older than the lifetime.
  void Expire(double now_s);

  /// Circular mean heading of the live crumbs within radius_m of (x, y), if any.
  std::optional<double> MeanHeadingNear(double x_m, double y_m, double radius_m) const;

  size_t size() const { return crumbs_.size(); }

  /// The crumbs alive at the last Expire(), in order of arrival.
  std::vector<protocol::Crumb> Live() const;

 private:
  struct Entry {
    protocol::Crumb crumb;
    double expires_s;
  };
  double lifetime_s_;
  bool from_drop_;
  double now_s_ = -1e300;  // the last Expire(): from_drop expiries are not in arrival order
  // in order of arrival, so expiry trims the front. A query scans them all: a grid of cells cost
  // more in lookups than it saved here (the Python twin, where a crumb's test costs 50-100x more,
  // has one)
  std::vector<Entry> crumbs_;
  size_t first_live_ = 0;
};

}  // namespace arena::controllers
