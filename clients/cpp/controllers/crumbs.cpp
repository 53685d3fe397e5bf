#include "crumbs.h"

#include <cmath>

namespace arena::controllers {

std::optional<double> CircularMean(std::span<const double> headings_rad) {
  double sx = 0, sy = 0;
  for (double h : headings_rad) {
    sx += std::cos(h);
    sy += std::sin(h);
  }
  if (std::hypot(sx, sy) < 1e-9 * std::max<size_t>(1, headings_rad.size())) return std::nullopt;
  return std::atan2(sy, sx);
}

void GlobalCrumbs::Add(std::span<const protocol::Crumb> crumbs, double now_s) {
  for (const auto& c : crumbs) crumbs_.push_back({c, (from_drop_ ? c.time_s : now_s) + lifetime_s_});
}

std::vector<protocol::Crumb> GlobalCrumbs::Live() const {
  std::vector<protocol::Crumb> out;
  for (size_t i = first_live_; i < crumbs_.size(); ++i)
    if (crumbs_[i].expires_s > now_s_) out.push_back(crumbs_[i].crumb);
  return out;
}

void GlobalCrumbs::Expire(double now_s) {
  now_s_ = now_s;
  while (first_live_ < crumbs_.size() && crumbs_[first_live_].expires_s <= now_s) ++first_live_;
  // compact now and then so the list does not grow without bound
  if (first_live_ > 1024 && first_live_ * 2 > crumbs_.size()) {
    crumbs_.erase(crumbs_.begin(), crumbs_.begin() + std::ptrdiff_t(first_live_));
    first_live_ = 0;
  }
}

std::optional<double> GlobalCrumbs::MeanHeadingNear(double x_m, double y_m, double radius_m) const {
  double sx = 0, sy = 0;
  int n = 0;
  const double r2 = radius_m * radius_m;
  for (size_t i = first_live_; i < crumbs_.size(); ++i) {
    const auto& c = crumbs_[i].crumb;
    if (crumbs_[i].expires_s <= now_s_) continue;  // from_drop: an expired crumb behind a live one
    const double dx = c.x_m - x_m, dy = c.y_m - y_m;
    if (dx * dx + dy * dy > r2) continue;
    sx += std::cos(c.heading_rad);
    sy += std::sin(c.heading_rad);
    ++n;
  }
  if (n == 0 || std::hypot(sx, sy) < 1e-9 * n) return std::nullopt;
  return std::atan2(sy, sx);
}

}  // namespace arena::controllers
