#include "arena/net/server.h"

#include <utility>  // boost 1.74 asio needs std::exchange declared first
#include <boost/asio.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "arena/core/world.h"
#include "arena/protocol/codec.h"
#include "session.h"

namespace arena::net {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using protocol::ErrorCode;
using protocol::Mode;
using Clock = std::chrono::steady_clock;

namespace {

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string RandomRunId() {
  // not a simulation draw: only names the run on the crumb channel
  std::random_device rd;
  static const char* kHex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 12; ++i) id += kHex[rd() % 16];
  return id;
}

}  // namespace

// what the metrics say about each robot
struct RobotRecord {
  std::string controller;          // name given in join
  bool claimed = false;
  std::optional<int64_t> broken_tick;
  std::string broken_reason;       // "deadline" or "disconnect"
  int disconnects = 0;
  std::map<std::string, double> report;
};

struct Server::Impl : SessionHost {
  Impl(WorldDef def, ServerOptions options, ServerHooks h)
      : opt(std::move(options)),
        hooks(std::move(h)),
        world(std::move(def), opt.seed),
        acceptor(io),
        crumb_socket(io),
        signals(io, SIGINT, SIGTERM),
        tick_timer(io),
        deadline_timer(io),
        start_timer(io),
        linger_timer(io) {
    run_id = opt.run_id.empty() ? RandomRunId() : opt.run_id;
    const int n = world.robot_count();
    owner.assign(n, -1);
    records.resize(n);
    awaiting.assign(n, 0);
    pending.resize(n);
    if (opt.wait_for < 0 || opt.wait_for > n) opt.wait_for = n;
    // TCP on the given host (loopback by default)
    const tcp::endpoint endpoint(asio::ip::make_address(opt.host), opt.port);
    acceptor.open(endpoint.protocol());
    acceptor.set_option(tcp::acceptor::reuse_address(true));
    acceptor.bind(endpoint);
    acceptor.listen();
    // the crumb channel: every process on the host binds the same port with SO_REUSEADDR
    crumb_socket.open(udp::v4());
    crumb_socket.set_option(udp::socket::reuse_address(true));
    crumb_socket.set_option(asio::socket_base::broadcast(true));
    crumb_socket.bind(udp::endpoint(asio::ip::address_v4::any(), opt.crumb_port));
    crumb_port = crumb_socket.local_endpoint().port();
  }

  // --- the run ------------------------------------------------------------------------

  void Begin() {
    Accept();
    ReceiveCrumb();
    signals.async_wait([this](boost::system::error_code ec, int signo) {
      if (!ec) End(signo == SIGINT ? "sigint" : "sigterm");
    });
    if (ClaimedCount() >= opt.wait_for) {
      asio::post(io, [this] { StartTicks(); });
    } else {
      start_timer.expires_after(Seconds(opt.start_timeout_s));
      start_timer.async_wait([this](boost::system::error_code ec) {
        if (ec || started || ended) return;
        spdlog::warn("start timeout: {} of {} robots claimed; starting anyway", ClaimedCount(), opt.wait_for);
        StartTicks();
      });
    }
  }

  int ClaimedCount() const { return int(std::count_if(owner.begin(), owner.end(), [](int o) { return o >= 0; })); }

  void StartTicks() {
    if (started || ended) return;
    started = true;
    start_timer.cancel();
    run_start = Clock::now();
    spdlog::info("run {} starts: {} robots, {} claimed, {} mode", run_id, world.robot_count(), ClaimedCount(),
                 protocol::ToString(opt.mode));
    Publish();
    if (opt.mode == Mode::kLockstep) {
      AwaitDemands();
    } else {
      next_tick_at = Clock::now() + Period();
      ScheduleRealtime();
    }
  }

  Clock::duration Period() const { return Seconds(world.def().physics.tick_s / opt.speedup); }

  void ScheduleRealtime() {
    tick_timer.expires_at(next_tick_at);
    tick_timer.async_wait([this](boost::system::error_code ec) {
      if (ec || ended) return;
      const auto now = Clock::now();
      lateness_ms.push_back(std::chrono::duration<double, std::milli>(now - next_tick_at).count());
      StepAndPublish();
      if (ended) return;
      next_tick_at += Period();
      if (next_tick_at < now) next_tick_at = now;  // fell behind: no burst of catch-up ticks
      ScheduleRealtime();
    });
  }

  void AwaitDemands() {
    awaiting_count = 0;
    for (int i = 0; i < world.robot_count(); ++i) {
      awaiting[i] = owner[i] >= 0 && !world.robot(i).broken;
      awaiting_count += awaiting[i];
    }
    if (awaiting_count == 0) {
      // nobody drives any robot: nothing can change but the clock
      End(ClaimedEver() ? "all_broken" : "no_controllers");
      return;
    }
    const int64_t tick = world.tick();
    deadline_timer.expires_after(Seconds(opt.deadline_s));
    deadline_timer.async_wait([this, tick](boost::system::error_code ec) {
      if (ec || ended || world.tick() != tick) return;
      for (int i = 0; i < world.robot_count(); ++i)
        if (awaiting[i]) Break(i, "deadline");
      Advance();
    });
  }

  bool ClaimedEver() const {
    return std::any_of(records.begin(), records.end(), [](const RobotRecord& r) { return r.claimed; });
  }

  void Advance() {
    deadline_timer.cancel();
    // demands are applied in robot order: the same inputs give the same run
    for (int i = 0; i < world.robot_count(); ++i)
      if (pending[i].has) {
        world.SetDemand(i, pending[i].speed, pending[i].turn);
        pending[i].has = false;
      }
    // every controller applies the announced datagrams in one canonical order
    due_now.assign(due_next.begin(), due_next.end());
    std::sort(due_now.begin(), due_now.end());
    due_next.clear();
    StepAndPublish();
    if (!ended) AwaitDemands();
  }

  void StepAndPublish() {
    const auto work_start = Clock::now();
    world.Step();
    if (hooks.on_tick) hooks.on_tick(world, LiveCrumbs());
    // end conditions
    const auto& task = world.task();
    if (task.first_goal_s && !deliveries_at_first_goal) deliveries_at_first_goal = task.deliveries;
    if (opt.progress_every_s > 0 && world.tick() % std::max<int64_t>(1, std::llround(opt.progress_every_s / world.def().physics.tick_s)) == 0)
      PrintProgress();
    if (opt.time_limit_s > 0 && world.time_s() >= opt.time_limit_s - 1e-9) return End("time_limit");
    if (opt.goal_window_s >= 0 && task.first_goal_s && world.time_s() >= *task.first_goal_s + opt.goal_window_s - 1e-9)
      return End("goal_window");
    Publish();
    tick_work_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - work_start).count());
  }

  void PrintProgress() {
    const auto& task = world.task();
    std::printf("progress t=%.1f deliveries=%d first_goal=%s broken=%d\n", world.time_s(), task.deliveries,
                task.first_goal_s ? fmt::format("{:.1f}", *task.first_goal_s).c_str() : "none",
                int(std::count_if(records.begin(), records.end(), [](const RobotRecord& r) { return r.broken_tick.has_value(); })));
    std::fflush(stdout);
  }

  void WriteCrumbs() {
    if (opt.crumbs_path.empty()) return;
    nlohmann::json crumbs = nlohmann::json::array();
    for (const CrumbMark& c : LiveCrumbs()) crumbs.push_back({c.position_m.x(), c.position_m.y(), c.heading_rad});
    std::ofstream out(opt.crumbs_path);
    out << crumbs.dump() << "\n";
    if (!out) spdlog::error("cannot write crumbs to {}", opt.crumbs_path);
  }

  void Publish() {
    std::string line;
    for (auto& [id, session] : sessions) {
      if (!session->joined() || session->closed()) continue;
      for (int robot : session->robots()) {
        if (world.robot(robot).broken || owner[robot] != id) continue;
        line.clear();
        protocol::EncodeSensor(MakeSensor(robot), line);
        session->Send(line, true);
      }
    }
  }

  const protocol::Sensor& MakeSensor(int i) {
    const RobotState& r = world.robot(i);
    const SensorReading& s = r.reading;
    const SensorSet& carry = world.def().robots.sensors;
    protocol::Sensor& m = sensor_scratch;
    m = protocol::Sensor{};
    m.robot = i;
    m.tick = s.tick;
    m.time_s = s.time_s;
    if (carry.position) m.position_m = std::array<double, 2>{s.position_m.x(), s.position_m.y()};
    if (carry.compass) m.heading_rad = s.heading_rad;
    if (carry.odometry) {
      m.speed_mps = s.speed_mps;
      m.turn_rate_radps = s.turn_rate_radps;
    }
    if (carry.sonar) m.sonar_m.emplace(s.sonar_m);
    if (s.laser_fresh) {
      m.laser_m.emplace();
      std::copy(s.laser_m.begin(), s.laser_m.end(), m.laser_m->begin());
    }
    if (s.regions_fresh) m.regions.emplace(s.regions);
    if (carry.landmarks) {
      m.home_bearing_rad = s.home_bearing_rad;
      m.goal_bearing_rad = s.goal_bearing_rad;
    }
    m.loaded = r.loaded;
    m.stalled = r.stalled;
    m.deliveries = r.deliveries;
    if (opt.mode == Mode::kLockstep) m.crumbs_due = due_now;
    return m;
  }

  void Break(int robot, const std::string& reason) {
    if (world.robot(robot).broken) return;
    world.SetBroken(robot);
    records[robot].broken_tick = world.tick();
    records[robot].broken_reason = reason;
    if (awaiting[robot]) {
      awaiting[robot] = 0;
      --awaiting_count;
    }
    spdlog::warn("robot {} broken at tick {}: {}", robot, world.tick(), reason);
    if (auto it = sessions.find(owner[robot]); it != sessions.end() && !it->second->closed())
      it->second->SendError(ErrorCode::kNotOwner, "robot " + std::to_string(robot) + " is broken (" + reason + ")",
                            false, robot);
  }

  void End(const std::string& reason) {
    if (ended) return;
    ended = true;
    end_reason = reason;
    wall_end = Clock::now();
    tick_timer.cancel();
    deadline_timer.cancel();
    start_timer.cancel();
    signals.cancel();
    boost::system::error_code ec;
    acceptor.close(ec);
    crumb_socket.close(ec);
    spdlog::info("run {} ends at tick {} ({:.1f} s simulated): {}", run_id, world.tick(), world.time_s(), reason);
    const std::string line = protocol::Encode(protocol::ServerMessage(protocol::End{reason, world.tick()}));
    for (auto& [id, session] : sessions) {
      session->Send(line);
      session->CloseAfterWrite();
    }
    try {
      if (hooks.on_end) hooks.on_end(world, LiveCrumbs());
    } catch (const std::exception& e) {
      spdlog::error("final picture: {}", e.what());
    }
    WriteMetrics();
    WriteCrumbs();
    // give the sessions a moment to flush their last lines, then stop
    linger_timer.expires_after(std::chrono::seconds(1));
    linger_timer.async_wait([this](boost::system::error_code) { io.stop(); });
    if (sessions.empty()) io.stop();
  }

  // --- connections --------------------------------------------------------------------

  void Accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
      if (ended || !acceptor.is_open()) return;
      if (!ec) {
        SessionLimits limits{opt.max_queued_messages, opt.max_unsent_bytes, opt.rate_per_robot_hz,
                             2.0 * opt.rate_per_robot_hz, opt.join_timeout_s};
        auto session = std::make_shared<Session>(std::move(socket), *this, next_session_id++, limits);
        if (int(sessions.size()) >= opt.max_connections) {
          ++refused_connections;
          session->Refuse(ErrorCode::kServerFull, "at most " + std::to_string(opt.max_connections) + " connections");
        } else {
          sessions[session->id()] = session;
          session->Start(HelloLine());
        }
      }
      Accept();
    });
  }

  std::string HelloLine() const {
    protocol::Hello h;
    h.server = "arena-server 0.1.0";
    h.capabilities = {"lockstep", "realtime", "crumbs", "laser", "multi_robot"};
    h.mode = opt.mode;
    h.tick_s = world.def().physics.tick_s;
    h.robots = world.robot_count();
    for (int i = 0; i < world.robot_count() && h.free_robots.size() < kMaxFreeListed; ++i)
      if (owner[i] < 0 && !world.robot(i).broken) h.free_robots.push_back(i);
    h.crumb_port = crumb_port;
    h.crumb_address = opt.crumb_address;
    h.run = run_id;
    return protocol::Encode(protocol::ServerMessage(h));
  }

  void OnMessage(Session& session, protocol::ClientMessage message) override {
    std::visit([&](auto& m) { Handle(session, m); }, message);
  }

  void Handle(Session& s, protocol::Join& join) {
    if (s.joined()) return s.SendError(ErrorCode::kAlreadyJoined, "this connection has joined already", false);
    const auto version = protocol::ParseVersion(join.protocol);
    if (!version || !protocol::IsCompatible(*version))
      return s.SendError(ErrorCode::kVersionMismatch,
                         "server speaks protocol " + std::string(protocol::kVersion) + ", client " + join.protocol, true);
    if (started && opt.mode == Mode::kLockstep)
      return s.SendError(ErrorCode::kRobotTaken, "this lockstep run has started: no more joins", false);
    std::vector<int> ids;
    const int n = world.robot_count();
    if (join.robots) {
      for (int id : *join.robots) {
        if (id < 0 || id >= n)
          return s.SendError(ErrorCode::kNoSuchRobot, "robot " + std::to_string(id) + " does not exist (0.." +
                                                          std::to_string(n - 1) + ")", false, id);
        if (owner[id] >= 0 || world.robot(id).broken)
          return s.SendError(ErrorCode::kRobotTaken,
                             "robot " + std::to_string(id) + (owner[id] >= 0 ? " has an owner" : " is broken"), false, id);
      }
      ids = *join.robots;
    } else {
      const int want = join.count.value_or(1);
      for (int i = 0; i < n && int(ids.size()) < want; ++i)
        if (owner[i] < 0 && !world.robot(i).broken) ids.push_back(i);
      if (int(ids.size()) < want)
        return s.SendError(ErrorCode::kRobotTaken, "asked for " + std::to_string(want) + " robots, " +
                                                       std::to_string(ids.size()) + " are free", false);
    }
    for (int id : ids) {
      owner[id] = s.id();
      records[id].claimed = true;
      records[id].controller = join.name;
    }
    s.SetJoined(join.name, ids);
    protocol::Welcome w{ids, opt.mode, world.tick(), run_id, opt.mode == Mode::kLockstep ? opt.deadline_s : 0.0};
    s.Send(protocol::Encode(protocol::ServerMessage(w)));
    spdlog::info("session {} ({}) '{}' drives {} robot(s)", s.id(), s.peer(), join.name, ids.size());
    if (!started) {
      if (ClaimedCount() >= opt.wait_for) StartTicks();
    } else {  // realtime: the robot is live at once
      std::string line;
      for (int id : ids) protocol::EncodeSensor(MakeSensor(id), line);
      s.Send(line, true);
    }
  }

  bool CheckOwner(Session& s, int robot) {
    if (!s.joined()) {
      s.SendError(ErrorCode::kNotJoined, "send join first", false);
      return false;
    }
    if (robot < 0 || robot >= world.robot_count()) {
      s.SendError(ErrorCode::kNoSuchRobot, "robot " + std::to_string(robot) + " does not exist", false, robot);
      return false;
    }
    if (owner[robot] != s.id()) {
      s.SendError(ErrorCode::kNotOwner, "robot " + std::to_string(robot) + " is not driven by this connection",
                  false, robot);
      return false;
    }
    return true;
  }

  void Handle(Session& s, protocol::Demand& d) {
    if (!CheckOwner(s, d.robot)) return;
    if (world.robot(d.robot).broken)
      return s.SendError(ErrorCode::kNotOwner, "robot " + std::to_string(d.robot) + " is broken", false, d.robot);
    if (opt.mode == Mode::kRealtime) {
      world.SetDemand(d.robot, d.speed_mps, d.turn_rate_radps);  // latest wins; clamped
      return;
    }
    // lockstep: the demand must answer the tick being waited for
    if (!started || d.tick < world.tick() || !awaiting[d.robot]) {
      if (started && d.tick == world.tick())
        return s.SendError(ErrorCode::kStaleTick, "robot " + std::to_string(d.robot) + " already answered tick " +
                                                      std::to_string(d.tick), false, d.robot);
      return s.SendError(ErrorCode::kStaleTick, "demand for tick " + std::to_string(d.tick) + ", the server waits for " +
                                                    std::to_string(world.tick()), false, d.robot);
    }
    if (d.tick > world.tick())
      return s.SendError(ErrorCode::kBadField, "demand.tick " + std::to_string(d.tick) + " is in the future (now " +
                                                   std::to_string(world.tick()) + ")", false, d.robot);
    pending[d.robot] = {true, d.speed_mps, d.turn_rate_radps};
    if (d.crumbs)
      for (auto& datagram : *d.crumbs) {
        // each id is announced once, and an id means one datagram: the first version kept
        const auto id = protocol::IdOf(datagram);
        const auto stored = store.find(id);
        if (datagram.run != run_id || datagram.sender != d.robot || announced.count(id) ||
            (stored != store.end() && !(stored->second == datagram))) {
          ++crumb_stats.rejected_copies;
          continue;
        }
        announced.insert(id);
        due_next.push_back(id);
        StoreDatagram(std::move(datagram));
      }
    awaiting[d.robot] = 0;
    if (--awaiting_count == 0) asio::post(io, [this, tick = world.tick()] {
      if (!ended && world.tick() == tick && awaiting_count == 0) Advance();
    });
  }

  void Handle(Session& s, protocol::Fetch& f) {
    if (!s.joined()) return s.SendError(ErrorCode::kNotJoined, "send join first", false);
    // as many of the requested datagrams as fit in one line; the client asks again for the rest
    protocol::Datagrams reply;
    size_t bytes = 64;
    for (const auto& id : f.ids)
      if (auto it = store.find(id); it != store.end()) {
        bytes += protocol::EncodeDatagram(it->second).size() + 1;
        if (bytes > protocol::kMaxLineBytes) break;
        reply.items.push_back(it->second);
      }
    ++crumb_stats.fetches;
    s.Send(protocol::Encode(protocol::ServerMessage(reply)));
  }

  void Handle(Session& s, protocol::Report& r) {
    if (!CheckOwner(s, r.robot)) return;
    for (auto& [k, v] : r.values) records[r.robot].report[k] = v;
  }

  void Handle(Session& s, protocol::Bye&) { s.CloseAfterWrite(); }

  double RateClockSeconds() const override { return world.time_s(); }

  void OnClosed(Session& s) override {
    for (int robot : s.robots()) {
      if (owner[robot] != s.id()) continue;
      owner[robot] = -1;
      ++records[robot].disconnects;
      if (ended) continue;
      if (opt.mode == Mode::kLockstep && started) {
        Break(robot, "disconnect");
      } else {
        world.SetDemand(robot, 0.0, 0.0);  // realtime: the robot waits for a new owner
        spdlog::info("robot {} free again: its controller disconnected", robot);
      }
    }
    const int id = s.id();
    asio::post(io, [this, id] {
      if (auto it = sessions.find(id); it != sessions.end()) {
        closed_stats.sensor_dropped += it->second->stats().sensor_dropped;
        closed_stats.errors_sent += it->second->stats().errors_sent;
        closed_stats.rate_limited += it->second->stats().rate_limited;
        sessions.erase(it);
      }
      if (ended && sessions.empty()) io.stop();
    });
    if (opt.mode == Mode::kLockstep && started && !ended && awaiting_count == 0)
      asio::post(io, [this, tick = world.tick()] {
        if (!ended && world.tick() == tick && awaiting_count == 0) Advance();
      });
  }

  // --- the crumb channel --------------------------------------------------------------

  void ReceiveCrumb() {
    crumb_socket.async_receive_from(asio::buffer(udp_buffer), udp_sender, [this](boost::system::error_code ec, size_t n) {
      if (ended || !crumb_socket.is_open()) return;
      if (!ec) {
        auto decoded = protocol::DecodeDatagram(std::string_view(udp_buffer.data(), n));
        if (!decoded) {
          ++crumb_stats.malformed;
        } else if (decoded.value().run != run_id) {
          ++crumb_stats.foreign;
        } else {
          ++crumb_stats.datagrams_heard;
          StoreDatagram(std::move(decoded).value());
        }
      }
      ReceiveCrumb();
    });
  }

  void StoreDatagram(protocol::CrumbDatagram datagram) {
    const auto id = protocol::IdOf(datagram);
    if (store.count(id)) return;
    crumb_stats.crumbs += datagram.crumbs.size();
    for (const auto& c : datagram.crumbs) drawn.push_back({{Vec2(c.x_m, c.y_m), c.heading_rad}, c.time_s});
    store.emplace(id, std::move(datagram));
  }

  std::span<const CrumbMark> LiveCrumbs() {
    // crumbs evaporate after their lifetime (paper, section 4)
    const double oldest = world.time_s() - opt.crumb_lifetime_s;
    while (!drawn.empty() && drawn.front().time_s < oldest) drawn.pop_front();
    live_marks.clear();
    for (const auto& d : drawn)
      if (d.time_s >= oldest) live_marks.push_back(d.mark);
    return live_marks;
  }

  // --- metrics ------------------------------------------------------------------------

  void WriteMetrics() {
    if (opt.metrics_path.empty()) return;
    using nlohmann::json;
    const auto& task = world.task();
    json robots = json::array();
    int broken = 0;
    for (int i = 0; i < world.robot_count(); ++i) {
      const RobotState& r = world.robot(i);
      const RobotRecord& rec = records[i];
      json j = {{"id", i}, {"controller", rec.controller}, {"claimed", rec.claimed}, {"deliveries", r.deliveries},
                {"loaded", r.loaded}, {"broken", r.broken}, {"disconnects", rec.disconnects},
                {"odometer_m", r.odometer_m}, {"report", rec.report}};
      if (rec.broken_tick) {
        j["broken_tick"] = *rec.broken_tick;
        j["broken_time_s"] = *rec.broken_tick * world.def().physics.tick_s;
        j["broken_reason"] = rec.broken_reason;
        ++broken;
      }
      robots.push_back(j);
    }
    const double wall = std::chrono::duration<double>((started ? wall_end - run_start : Clock::duration{})).count();
    json m = {{"world", opt.world_name}, {"seed", opt.seed}, {"mode", protocol::ToString(opt.mode)},
              {"run", run_id}, {"end_reason", end_reason}, {"robots", world.robot_count()},
              {"robots_claimed", ClaimedCount()}, {"ticks", world.tick()}, {"simulated_s", world.time_s()},
              {"wall_s", wall}, {"real_time_factor", wall > 0 ? world.time_s() / wall : 0.0},
              {"deliveries_total", task.deliveries},
              {"goal_window_s", opt.goal_window_s}, {"time_limit_s", opt.time_limit_s},
              {"stalled_robot_ticks", task.stalled_robot_ticks}, {"broken_robots", broken},
              {"state_hash", std::to_string(world.StateHash())},
              {"noise", {{"position_variance_m2", world.def().noise.position_variance_m2},
                         {"compass_stddev_rad", world.def().noise.compass_stddev_rad},
                         {"drift_m_per_sqrt_m", world.def().noise.drift_m_per_sqrt_m}}},
              {"crumb_channel", {{"datagrams_stored", store.size()}, {"datagrams_heard", crumb_stats.datagrams_heard},
                                 {"crumbs", crumb_stats.crumbs}, {"malformed_dropped", crumb_stats.malformed},
                                 {"foreign_run_dropped", crumb_stats.foreign},
                                 {"rejected_copies", crumb_stats.rejected_copies}, {"fetches", crumb_stats.fetches}}},
              {"per_robot", robots}};
    m["time_to_first_goal_s"] = task.first_goal_s ? json(*task.first_goal_s) : json(nullptr);
    m["first_goal_robot"] = task.first_goal_robot ? json(*task.first_goal_robot) : json(nullptr);
    // deliveries within the window after the first goal (paper, section 5.2.2)
    m["deliveries"] = task.first_goal_s ? task.deliveries - deliveries_at_first_goal.value_or(0) : 0;
    json sessions_json = {{"refused_connections", refused_connections}};
    uint64_t dropped = 0, errors = 0, limited = 0;
    for (auto& [id, s] : sessions) {
      dropped += s->stats().sensor_dropped;
      errors += s->stats().errors_sent;
      limited += s->stats().rate_limited;
    }
    sessions_json["sensor_dropped"] = dropped + closed_stats.sensor_dropped;
    sessions_json["errors_sent"] = errors + closed_stats.errors_sent;
    sessions_json["rate_limited"] = limited + closed_stats.rate_limited;
    m["sessions"] = sessions_json;
    auto percentiles = [](std::vector<double> l) {
      std::sort(l.begin(), l.end());
      auto pct = [&](double p) { return l[std::min(l.size() - 1, size_t(p * (l.size() - 1) + 0.5))]; };
      return json{{"p50", pct(0.5)}, {"p90", pct(0.9)}, {"p99", pct(0.99)}, {"max", l.back()}, {"ticks", l.size()}};
    };
    // realtime: how late each tick started; both modes: how long stepping and publishing took
    if (!lateness_ms.empty()) m["tick_lateness_ms"] = percentiles(lateness_ms);
    if (!tick_work_ms.empty()) m["tick_work_ms"] = percentiles(tick_work_ms);
    std::ofstream out(opt.metrics_path);
    out << m.dump(2) << "\n";
    if (!out) spdlog::error("cannot write metrics to {}", opt.metrics_path);
  }

  // --- state --------------------------------------------------------------------------

  static constexpr size_t kMaxFreeListed = 1000;
  asio::io_context io;
  ServerOptions opt;
  ServerHooks hooks;
  World world;
  tcp::acceptor acceptor;
  udp::socket crumb_socket;
  asio::signal_set signals;
  asio::steady_timer tick_timer, deadline_timer, start_timer, linger_timer;
  std::string run_id;
  std::map<int, std::shared_ptr<Session>> sessions;
  int next_session_id = 0;
  uint64_t refused_connections = 0;
  SessionStats closed_stats;
  std::vector<int> owner;  // robot -> session id, -1 when free
  std::vector<RobotRecord> records;
  bool started = false, ended = false;
  std::string end_reason;
  Clock::time_point run_start, wall_end, next_tick_at;
  std::vector<double> lateness_ms, tick_work_ms;
  std::optional<int> deliveries_at_first_goal;
  // lockstep
  struct Pending {
    bool has = false;
    double speed = 0, turn = 0;
  };
  std::vector<char> awaiting;
  int awaiting_count = 0;
  std::vector<Pending> pending;
  std::vector<protocol::DatagramId> due_now, due_next;
  std::set<protocol::DatagramId> announced;
  // crumbs
  std::map<protocol::DatagramId, protocol::CrumbDatagram> store;
  struct Drawn {
    CrumbMark mark;
    double time_s;
  };
  std::deque<Drawn> drawn;
  std::vector<CrumbMark> live_marks;
  struct {
    uint64_t datagrams_heard = 0, crumbs = 0, malformed = 0, foreign = 0, rejected_copies = 0, fetches = 0;
  } crumb_stats;
  udp::endpoint udp_sender;
  std::array<char, 65536> udp_buffer;
  protocol::Sensor sensor_scratch;

  uint16_t crumb_port = 0;  // the bound UDP port (kept: the socket closes at the end)
};

Server::Server(WorldDef world, ServerOptions options, ServerHooks hooks)
    : impl_(std::make_unique<Impl>(std::move(world), std::move(options), std::move(hooks))) {
}

Server::~Server() = default;

uint16_t Server::tcp_port() const { return impl_->acceptor.local_endpoint().port(); }
uint16_t Server::udp_port() const { return impl_->crumb_port; }
const std::string& Server::run_id() const { return impl_->run_id; }

std::string Server::Run() {
  impl_->Begin();
  impl_->io.run();
  if (!impl_->ended) impl_->End("stopped");
  return impl_->end_reason;
}

void Server::Stop(const std::string& reason) {
  asio::post(impl_->io, [this, reason] { impl_->End(reason); });
}

}  // namespace arena::net
