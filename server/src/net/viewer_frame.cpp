#include "arena/net/viewer_frame.h"

#include <fmt/format.h>

namespace arena::net {

using nlohmann::json;

namespace {
// shortest text that reads back as the same double, so the page shows the exact poses
void Num(std::string& out, double v) { fmt::format_to(std::back_inserter(out), "{}", v); }
}  // namespace

std::string EncodeViewerMap(const WorldDef& def, const RecordingInfo& info, const json& extra) {
  json m = RecordingHeaderJson(def, info);
  m["type"] = "map";
  m["sonar_angles_rad"] = kSonarAngles;
  m["laser_geometry"] = {{"first_rad", protocol::kLaserFirst_rad},
                         {"step_rad", protocol::kLaserStep_rad},
                         {"beams", kLaserBeams},
                         {"max_m", kLaserMax_m}};
  m["sonar_max_m"] = kSonarMax_m;
  for (const auto& [key, value] : extra.items()) m[key] = value;
  return m.dump();
}

std::string EncodeViewerFrame(const Snapshot& s, const json& status) {
  // {"type":"frame","tick":..,"time_s":..,"deliveries":..,"first_goal_s":..|null,"first_goal_robot":..|null,
  //  "robots":[[x,y,a,ex,ey,eh,flags,deliveries],...],"crumbs":[[x,y,h],...],"status":{...}}
  std::string out;
  out.reserve(64 + 120 * s.robots.size() + 40 * s.crumbs.size());
  fmt::format_to(std::back_inserter(out), "{{\"type\":\"frame\",\"tick\":{},\"time_s\":", s.tick);
  Num(out, s.time_s);
  fmt::format_to(std::back_inserter(out), ",\"deliveries\":{},\"first_goal_s\":", s.deliveries);
  if (s.first_goal_s)
    Num(out, *s.first_goal_s);
  else
    out += "null";
  out += ",\"first_goal_robot\":";
  out += s.first_goal_robot ? std::to_string(*s.first_goal_robot) : "null";
  out += ",\"robots\":[";
  for (size_t i = 0; i < s.robots.size(); ++i) {
    const RobotSnapshot& r = s.robots[i];
    out += i ? ",[" : "[";
    for (double v :
         {r.position_m.x(), r.position_m.y(), r.angle_rad, r.estimate_m.x(), r.estimate_m.y(), r.estimate_rad}) {
      Num(out, v);
      out += ',';
    }
    fmt::format_to(std::back_inserter(out), "{},{}]", RobotFlags(r), r.deliveries);
  }
  out += "],\"crumbs\":[";
  for (size_t i = 0; i < s.crumbs.size(); ++i) {
    const CrumbMark& c = s.crumbs[i];
    fmt::format_to(std::back_inserter(out), "{}[{:.3f},{:.3f},{:.3f}]", i ? "," : "", c.position_m.x(),
                   c.position_m.y(), c.heading_rad);
  }
  out += "],\"status\":";
  out += status.dump();
  out += '}';
  return out;
}

std::string EncodeViewerDetail(const RobotDetail& d) {
  json j = {{"type", "detail"}, {"robot", d.robot}, {"tick", d.tick}, {"controller", d.controller}};
  j["report"] = d.report ? json(*d.report) : json::object();
  if (d.reading) {
    const SensorReading& r = *d.reading;
    j["sonar_m"] = r.sonar_m;
    j["regions"] = r.regions;
    j["speed_mps"] = r.speed_mps;
    j["turn_rate_radps"] = r.turn_rate_radps;
    j["home_bearing_rad"] = r.home_bearing_rad;
    j["goal_bearing_rad"] = r.goal_bearing_rad;
    if (d.laser && !r.laser_m.empty()) j["laser_m"] = r.laser_m;
  }
  return j.dump();
}

}  // namespace arena::net
