// arena-controller: one of the paper's controllers (Random, Directed, Ant) driving one robot
// (or several) of an arena-server, over TCP, with crumbs on the UDP broadcast channel.
#include <csignal>
#include <memory>

#include "arena/cli.h"
#include "arena/client/client.h"
#include "arena/client/crumb_channel.h"
#include "controller.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
}

int main(int argc, char** argv) {
  using namespace arena;
  CLI::App app{"A robot controller of the paper: random, directed or ant."};
  std::string type = "ant", server = "127.0.0.1:0", name, log_level = "info";
  uint64_t seed = 1;
  std::vector<int> robots;
  int count = 1, report_every = 10;
  controllers::ControllerParams p;
  app.add_option("--type", type, "random, directed or ant")->check(CLI::IsMember({"random", "directed", "ant"}));
  app.add_option("--server", server, "HOST:PORT, unix:PATH or shm:PATH of arena-server (or its 'listening' line)")
      ->required();
  app.add_option("--robot", robots, "robot ids to drive (default: the next free one)");
  app.add_option("--count", count, "how many free robots to drive when --robot is not given");
  app.add_option("--seed", seed, "seed of the controller's random choices");
  bool seed_per_robot = false;
  app.add_flag("--seed-per-robot", seed_per_robot,
               "robot ID's choices are seeded as if it ran alone with --seed SEED+ID (packed trials)");
  app.add_option("--name", name, "name shown in the server's metrics (default: the type)");
  app.add_option("--report-every", report_every, "ticks between statistics reports to the server");
  auto& m = p.motion;
  app.add_option("--speed", m.cruise_speed_mps, "cruise speed, m/s (ours)")->capture_default_str();
  app.add_option("--max-turn", m.max_turn_radps, "fastest turn, rad/s (ours)")->capture_default_str();
  app.add_option("--heading-tolerance", m.heading_tolerance_rad, "FollowHeading: turn in place above this error, rad")
      ->capture_default_str();
  app.add_option("--heading-gain", m.heading_gain, "FollowHeading: turn rate per radian of error")
      ->capture_default_str();
  app.add_option("--obstacle-near", m.obstacle_near_m, "RandomWalk: an obstacle this close in front is nearby, m")
      ->capture_default_str();
  app.add_option("--avoid-range", m.avoid_range_m, "SteerToAvoid: side obstacles within this steer away, m")
      ->capture_default_str();
  app.add_option("--side-range", m.side_range_m, "SteerToAvoid: range of the +-90 deg beams, m")->capture_default_str();
  app.add_option("--stop-range", m.stop_range_m, "SteerToAvoid: stop for an obstacle this close in front, m")
      ->capture_default_str();
  app.add_option("--avoid-turn", m.avoid_turn_radps, "SteerToAvoid: turn rate away from obstacles, rad/s")
      ->capture_default_str();
  app.add_option("--avoid-speed", m.avoid_speed_fraction, "SteerToAvoid: steer at this fraction of cruise speed")
      ->capture_default_str();
  app.add_flag("--steer-stop", m.steer_stop, "SteerToAvoid: stop while steering (paper 5.1's words)");
  auto& f = p.frustration;
  app.add_option("--slow-speed", f.slow_speed_mps, "Frustration: speed counted as very low, m/s (ours)")
      ->capture_default_str();
  app.add_option("--patience", f.patience_s, "Frustration: how long very low means stuck, s (ours)")
      ->capture_default_str();
  app.add_option("--frustration-latch", f.latch_s, "Frustration: RandomWalk for this long, s (paper: 3)")
      ->capture_default_str();
  auto& a = p.ant;
  app.add_option("--crumb-interval", a.crumb_interval_s, "Ant: seconds between dropped crumbs (ours)")
      ->capture_default_str();
  app.add_option("--crumb-radius", a.radius_m, "Ant: crumbs within this radius count, m (ours)")->capture_default_str();
  app.add_option("--crumb-lifetime", a.lifetime_s, "Ant: seconds a crumb lives on the global list (paper: 20)")
      ->capture_default_str();
  std::string lifetime_from = "announce";
  app.add_option("--crumb-lifetime-from", lifetime_from, "Ant: the lifetime counts from the announcement or the drop")
      ->check(CLI::IsMember({"announce", "drop"}))
      ->capture_default_str();
  app.add_option("--announce-span", a.announce_span_s,
                 "Ant: an announcement carries the last this many seconds of path; 0: all (ours)")
      ->capture_default_str();
  cli::AddStandardOptions(app, "arena-controller", log_level);
  CLI11_PARSE(app, argc, argv);
  a.lifetime_from_drop = lifetime_from == "drop";
  cli::StartLogging("arena-controller", log_level);
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::signal(SIGINT, [](int) { g_stop = 1; });

  try {
    const auto address = client::ParseAddress(server);
    client::ConnectOptions options{address.host, address.port, name.empty() ? type : name, robots, count};
    options.unix_path = address.unix_path;
    options.shared_memory = address.shared_memory;
    client::Client link(options);
    client::CrumbChannel channel(uint16_t(link.hello().crumb_port), link.hello().crumb_address, link.hello().run,
                                 link.welcome().crumb_key);
    client::CrumbInbox inbox(channel, link);
    const auto kind = controllers::ParseKind(type);
    std::map<int, std::unique_ptr<controllers::Controller>> brains;
    for (int id : link.welcome().robots)
      brains[id] = std::make_unique<controllers::Controller>(
          kind, p, (seed + (seed_per_robot ? uint64_t(id) : 0)) * 1000003ull + uint64_t(id));

    while (!g_stop) {
      auto sensor = link.NextSensor(1.0);
      if (!sensor) {
        if (link.end() || link.closed()) break;
        continue;  // timeout: check for a signal, wait again
      }
      auto it = brains.find(sensor->robot);
      if (it == brains.end()) continue;
      auto& brain = *it->second;
      if (sensor->failed) {
        // a failed robot (PROTOCOL.md section 5): its radio is off and its demand is refused, but
        // the demand still answers the tick, so the controller stays in step for a repair
        link.SendDemand(sensor->robot, sensor->tick, 0.0, 0.0, {});
        continue;
      }
      const auto received = inbox.Collect(*sensor);
      auto out = brain.Step(*sensor, received);
      std::vector<protocol::CrumbDatagram> sent;
      if (!out.announce.empty()) sent = channel.Broadcast(sensor->robot, out.announce);
      // the report goes before the demand: a lockstep run may end as soon as the last demand is in
      if (report_every > 0 && sensor->tick % report_every == 0) {
        auto values = brain.Report();
        values["datagrams_sent"] = double(channel.stats().datagrams_sent);
        values["datagrams_fetched"] = double(channel.stats().fetched);
        link.SendReport(sensor->robot, values);
      }
      link.SendDemand(sensor->robot, sensor->tick, out.command.speed_mps, out.command.turn_rate_radps, sent);
    }
    link.Bye();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
