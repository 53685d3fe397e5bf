#include "metrics_writer.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace arena::net {

using nlohmann::json;

json Percentiles(std::vector<double> l) {
  std::sort(l.begin(), l.end());
  auto pct = [&](double p) { return l[std::min(l.size() - 1, size_t(p * (l.size() - 1) + 0.5))]; };
  return json{{"p50", pct(0.5)}, {"p90", pct(0.9)}, {"p99", pct(0.99)}, {"max", l.back()}, {"ticks", l.size()}};
}

json MetricsJson(const RunSummary& run) {
  const World& world = run.world;
  const ServerOptions& opt = run.options;
  const auto& task = world.task();
  json robots = json::array();
  int broken = 0;
  for (int i = 0; i < world.robot_count(); ++i) {
    const RobotState& r = world.robot(i);
    const RobotRecord& rec = run.records[i];
    json j = {{"id", i},
              {"controller", rec.controller},
              {"claimed", rec.claimed},
              {"deliveries", r.deliveries},
              {"loaded", r.loaded},
              {"broken", r.broken},
              {"failed", r.failed},
              {"disconnects", rec.disconnects},
              {"odometer_m", r.odometer_m},
              {"report", rec.report}};
    if (rec.report_names_dropped > 0) j["report_names_dropped"] = rec.report_names_dropped;
    if (rec.broken_tick) {
      j["broken_tick"] = *rec.broken_tick;
      j["broken_time_s"] = *rec.broken_tick * world.def().physics.tick_s;
      j["broken_reason"] = rec.broken_reason;
      ++broken;
    }
    robots.push_back(j);
  }
  const double wall = run.wall_s;
  const CrumbStats& c = run.crumbs;
  json m = {{"world", opt.world_name},
            {"seed", opt.seed},
            {"mode", protocol::ToString(opt.mode)},
            {"run", run.run_id},
            {"end_reason", run.end_reason},
            {"robots", world.robot_count()},
            {"robots_claimed", run.robots_claimed},
            {"ticks", world.tick()},
            {"simulated_s", world.time_s()},
            {"wall_s", wall},
            {"real_time_factor", wall > 0 ? world.time_s() / wall : 0.0},
            {"deliveries_total", task.deliveries},
            {"goal_window_s", opt.goal_window_s},
            {"time_limit_s", opt.time_limit_s},
            {"stalled_robot_ticks", task.stalled_robot_ticks},
            {"broken_robots", broken},
            {"state_hash", std::to_string(world.StateHash())},
            {"noise",
             {{"position_variance_m2", world.def().noise.position_variance_m2},
              {"compass_stddev_rad", world.def().noise.compass_stddev_rad},
              {"drift_m_per_sqrt_m", world.def().noise.drift_m_per_sqrt_m}}},
            {"crumb_channel",
             {{"datagrams_stored", run.datagrams_stored},
              {"datagrams_heard", c.datagrams_heard},
              {"crumbs", c.crumbs},
              {"unauthenticated_dropped", c.unauthenticated},
              {"malformed_dropped", c.malformed},
              {"foreign_run_dropped", c.foreign},
              {"rejected_copies", c.rejected_copies},
              {"overruled_copies", c.overruled},
              {"fetches", c.fetches},
              {"datagrams_expired", c.expired},
              {"datagrams_evicted", c.evicted}}},
            {"per_robot", robots}};
  m["time_to_first_goal_s"] = task.first_goal_s ? json(*task.first_goal_s) : json(nullptr);
  m["first_goal_robot"] = task.first_goal_robot ? json(*task.first_goal_robot) : json(nullptr);
  // deliveries within the window after the first goal (paper, section 5.2.2)
  m["deliveries"] = task.first_goal_s ? task.deliveries - run.deliveries_at_first_goal.value_or(0) : 0;
  // failures and map events (world file `failures`, `map_events`)
  const DisruptionStats& d = world.disruptions();
  int failed_now = 0;
  for (int i = 0; i < world.robot_count(); ++i) failed_now += world.robot(i).failed;
  m["disruptions"] = {{"failures", d.failures},
                      {"repairs", d.repairs},
                      {"failed_at_end", failed_now},
                      {"map_events_applied", d.map_events},
                      {"map_events_pending", world.pending_map_events()}};
  // false when the run ended (time limit, shutdown) before the window after the first goal was over,
  // or no robot reached the goal: then deliveries is not the paper's success score
  m["window_complete"] = task.first_goal_s.has_value() && opt.goal_window_s >= 0 &&
                         world.time_s() >= *task.first_goal_s + opt.goal_window_s - 1e-9;
  m["sessions"] = {{"refused_connections", run.refused_connections},
                   {"sensor_dropped", run.sessions.sensor_dropped},
                   {"errors_sent", run.sessions.errors_sent},
                   {"rate_limited", run.sessions.rate_limited}};
  // realtime: how late each tick started; both modes: how long stepping and publishing took
  if (!run.tick_lateness_ms.empty())
    m["tick_lateness_ms"] = Percentiles({run.tick_lateness_ms.begin(), run.tick_lateness_ms.end()});
  if (!run.tick_work_ms.empty()) m["tick_work_ms"] = Percentiles({run.tick_work_ms.begin(), run.tick_work_ms.end()});
  return m;
}

bool WriteJsonFile(const std::string& path, const json& j, int indent, const std::string& what) {
  // written beside the target and renamed over it: a reader (or a kill) never sees half a file
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary);
    out << j.dump(indent) << "\n";
    out.close();
    if (!out) {
      spdlog::error("cannot write {} to {}", what, temporary);
      std::remove(temporary.c_str());
      return false;
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    spdlog::error("cannot write {} to {}: {}", what, path, std::strerror(errno));
    std::remove(temporary.c_str());
    return false;
  }
  return true;
}

json CrumbsJson(std::span<const CrumbMark> crumbs) {
  json list = json::array();
  for (const CrumbMark& c : crumbs) list.push_back({c.position_m.x(), c.position_m.y(), c.heading_rad});
  return list;
}

}  // namespace arena::net
