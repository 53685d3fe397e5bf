#include "arena/net/server.h"

#include <sched.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "arena/protocol/codec.h"
#include "metrics_writer.h"
#include "sensor_message.h"
#include "server_impl.h"

namespace arena::net {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using protocol::ErrorCode;
using protocol::Mode;

namespace {

std::string RandomRunId() {
  // not a simulation draw: only names the run on the crumb channel
  std::random_device rd;
  static const char* kHex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 12; ++i) id += kHex[rd() % 16];
  return id;
}

ServerOptions Normalised(ServerOptions opt, int robots) {
  if (opt.wait_for < 0 || opt.wait_for > robots) opt.wait_for = robots;
  if (opt.run_id.empty()) opt.run_id = RandomRunId();
  return opt;
}

}  // namespace

Server::Impl::Impl(WorldDef def, ServerOptions options, ServerHooks h)
    : world(std::move(def), options.seed),
      opt(Normalised(std::move(options), world.robot_count())),
      hooks(std::move(h)),
      acceptor(io),
      unix_acceptor(io),
      crumb_socket(io),
      signals(io, SIGINT, SIGTERM),
      start_timer(io),
      linger_timer(io),
      clock(io),
      barrier(io),
      registry(world.robot_count(), opt.max_connections),
      relay(opt.run_id, opt.max_stored_datagrams),
      radio(world.def().radio, opt.seed, world.robot_count()) {
  if (radio.on() && opt.mode == Mode::kRealtime)
    realtime_radio = std::make_unique<RealtimeRadio>(
        io, opt.crumb_address, [this](int session, std::string_view payload) { RelayHeard(session, payload); });
  // TCP on the given host (loopback by default)
  const tcp::endpoint endpoint(asio::ip::make_address(opt.host), opt.port);
  acceptor.open(endpoint.protocol());
  acceptor.set_option(tcp::acceptor::reuse_address(true));
  acceptor.bind(endpoint);
  acceptor.listen();
  if (!opt.unix_path.empty()) {
    // a socket file left by a run that died would make bind fail
    if (std::filesystem::is_socket(opt.unix_path)) std::filesystem::remove(opt.unix_path);
    unix_acceptor.open();
    unix_acceptor.bind(asio::local::stream_protocol::endpoint(opt.unix_path));
    unix_acceptor.listen();
  }
  // the crumb channel: every process on the host binds the same port with SO_REUSEADDR
  crumb_socket.open(udp::v4());
  crumb_socket.set_option(udp::socket::reuse_address(true));
  crumb_socket.set_option(asio::socket_base::broadcast(true));
  crumb_socket.bind(udp::endpoint(asio::ip::address_v4::any(), opt.crumb_port));
  crumb_port = crumb_socket.local_endpoint().port();
  if (ViewerHub::Wanted(opt))
    viewers = std::make_unique<ViewerHub>(
        io, world, registry, opt, [this] { return LiveCrumbs(); }, [this](bool p, double s) { return SetPace(p, s); });
}

void Server::Impl::Begin() {
  Accept(acceptor);
  if (unix_acceptor.is_open()) Accept(unix_acceptor);
  ReceiveCrumb();
  signals.async_wait([this](boost::system::error_code ec, int signo) {
    if (!ec) End(signo == SIGINT ? "sigint" : "sigterm");
  });
  if (registry.ClaimedCount() >= opt.wait_for) {
    asio::post(io, [this] { StartTicks(); });
  } else {
    start_timer.expires_after(Seconds(opt.start_timeout_s));
    start_timer.async_wait([this](boost::system::error_code ec) {
      if (ec || started || ended) return;
      spdlog::warn("start timeout: {} of {} robots claimed; starting anyway", registry.ClaimedCount(), opt.wait_for);
      StartTicks();
    });
  }
}

void Server::Impl::StartTicks() {
  if (started || ended) return;
  started = true;
  start_timer.cancel();
  run_start = Clock::now();
  spdlog::info("run {} starts: {} robots, {} claimed, {} mode", opt.run_id, world.robot_count(),
               registry.ClaimedCount(), protocol::ToString(opt.mode));
  if (viewers) viewers->AfterTick();
  Publish();
  if (opt.mode == Mode::kLockstep)
    AwaitDemands();
  else
    clock.StartRealtime(world.def().physics.tick_s / opt.speedup, [this] { StepAndPublish(); });
}

void Server::Impl::AwaitDemands() {
  const int awaited =
      barrier.Open(world.robot_count(), [this](int i) { return registry.owner(i) >= 0 && !world.robot(i).broken; });
  if (awaited == 0) {
    // nobody drives any robot: nothing can change but the clock
    End(registry.ClaimedEver() ? "all_broken" : "no_controllers");
    return;
  }
  barrier.Arm(opt.deadline_s, [this, tick = world.tick()] {
    if (ended || world.tick() != tick) return;
    for (int i = 0; i < world.robot_count(); ++i)
      if (barrier.awaiting(i)) Break(i, "deadline");
    Advance();
  });
  if (shared_links > 0) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(protocol::SharedLink::kSpinSeconds));
    asio::post(io, [this, tick = world.tick(), until] { PollLinks(tick, until); });
  }
}

// Lockstep over shared memory: the demands of this tick are read by polling the regions for up
// to SharedLink::kSpinSeconds, yielding the core between polls (to the controllers, if they run
// here), and in slices so that the other handlers (timers, sockets) run between them. Controllers
// need not ring while the server polls; after that it sleeps and they ring.
void Server::Impl::PollLinks(int64_t tick, Clock::time_point until) {
  if (ended || world.tick() != tick) return;  // that tick's demands came in through a doorbell
  SetLinksPolling(true);
  constexpr int kPollsPerSlice = 32;
  for (int i = 0; i < kPollsPerSlice; ++i) {
    for (auto& [id, session] : registry.sessions())
      if (session->shared_memory()) session->PollLink();
    // answered: Advance is posted, and its AwaitDemands polls again
    if (ended || barrier.awaiting_count() == 0) return;
    sched_yield();
  }
  if (Clock::now() < until) {
    asio::post(io, [this, tick, until] { PollLinks(tick, until); });
    return;
  }
  SetLinksPolling(false);
}

void Server::Impl::SetLinksPolling(bool polling) {
  for (auto& [id, session] : registry.sessions())
    if (session->shared_memory()) session->SetPolling(polling);
}

void Server::Impl::AdvanceWhenAnswered() {
  asio::post(io, [this, tick = world.tick()] {
    if (!ended && world.tick() == tick && barrier.awaiting_count() == 0) Advance();
  });
}

void Server::Impl::Advance() {
  barrier.Close(world);
  relay.AdvanceDue();
  if (radio.on()) {
    // sent on this tick, from where the senders are now
    std::vector<Vec2> positions(world.robot_count());
    for (int i = 0; i < world.robot_count(); ++i) positions[i] = world.robot(i).position_m;
    radio.Send(world.tick() + 1, relay.due(), positions);
  }
  StepAndPublish();
  if (!ended) AwaitDemands();
}

void Server::Impl::StepAndPublish() {
  const auto work_start = Clock::now();
  world.Step();
  if (radio.on()) radio.Deliver(world.tick());
  if (realtime_radio) realtime_radio->Flush(world.tick());
  // a datagram announced this tick stays fetchable for a while even with a very short crumb lifetime
  // (and the radio's latency)
  relay.Expire(world.time_s(),
               std::max(opt.crumb_lifetime_s, (10 + world.def().radio.latency_ticks) * world.def().physics.tick_s));
  if (hooks.on_tick) hooks.on_tick(world, LiveCrumbs());
  if (viewers) viewers->AfterTick();
  // end conditions
  const auto& task = world.task();
  if (task.first_goal_s && !deliveries_at_first_goal) deliveries_at_first_goal = task.deliveries;
  if (opt.progress_every_s > 0 &&
      world.tick() % std::max<int64_t>(1, std::llround(opt.progress_every_s / world.def().physics.tick_s)) == 0)
    PrintProgress();
  if (opt.time_limit_s > 0 && world.time_s() >= opt.time_limit_s - 1e-9) return End("time_limit");
  if (opt.goal_window_s >= 0 && task.first_goal_s && world.time_s() >= *task.first_goal_s + opt.goal_window_s - 1e-9)
    return End("goal_window");
  Publish();
  clock.RecordWork(Clock::now() - work_start);
}

void Server::Impl::PrintProgress() {
  const auto& task = world.task();
  const auto records = registry.records();
  std::printf("progress t=%.1f deliveries=%d first_goal=%s broken=%d\n", world.time_s(), task.deliveries,
              task.first_goal_s ? fmt::format("{:.1f}", *task.first_goal_s).c_str() : "none",
              int(std::count_if(records.begin(), records.end(),
                                [](const RobotRecord& r) { return r.broken_tick.has_value(); })));
  std::fflush(stdout);
}

void Server::Impl::Publish() {
  relay.Published(world.time_s());  // the due datagrams reach the controllers' lists with these messages
  std::string line;
  for (auto& [id, session] : registry.sessions()) {
    if (!session->joined() || session->closed()) continue;
    for (int robot : session->robots()) {
      if (world.robot(robot).broken || registry.owner(robot) != id) continue;
      line.clear();
      protocol::EncodeSensor(MakeSensor(world, robot, opt.mode, DueFor(robot)), line);
      session->Send(line, true, false);
    }
    session->Flush();  // the connection's lines of this tick in one write
  }
}

std::span<const CrumbMark> Server::Impl::LiveCrumbs() {
  return relay.LiveCrumbs(opt.crumb_lifetime_s, opt.crumb_lifetime_from_drop);
}

void Server::Impl::Break(int robot, const std::string& reason) {
  if (world.robot(robot).broken) return;
  world.SetBroken(robot);
  registry.record(robot).broken_tick = world.tick();
  registry.record(robot).broken_reason = reason;
  barrier.Drop(robot);
  spdlog::warn("robot {} broken at tick {}: {}", robot, world.tick(), reason);
  if (Session* s = registry.Find(registry.owner(robot)); s && !s->closed())
    s->SendError(ErrorCode::kNotOwner, "robot " + std::to_string(robot) + " is broken (" + reason + ")", false, robot);
}

void Server::Impl::End(const std::string& reason) {
  if (ended) return;
  ended = true;
  end_reason = reason;
  wall_end = Clock::now();
  clock.Stop();
  barrier.Cancel();
  SetLinksPolling(false);  // controllers ring again: their byes are read
  start_timer.cancel();
  signals.cancel();
  boost::system::error_code ec;
  acceptor.close(ec);
  if (unix_acceptor.is_open()) {
    unix_acceptor.close(ec);
    std::error_code removed;
    std::filesystem::remove(opt.unix_path, removed);
  }
  crumb_socket.close(ec);
  if (realtime_radio) realtime_radio->CloseAll();
  spdlog::info("run {} ends at tick {} ({:.1f} s simulated): {}", opt.run_id, world.tick(), world.time_s(), reason);
  const std::string line = protocol::Encode(protocol::ServerMessage(protocol::End{reason, world.tick()}));
  for (auto& [id, session] : registry.sessions()) {
    session->Send(line);
    session->CloseAfterWrite();
  }
  try {
    if (hooks.on_end) hooks.on_end(world, LiveCrumbs());
  } catch (const std::exception& e) {
    spdlog::error("final picture: {}", e.what());
  }
  WriteOutputs();
  if (viewers) viewers->End(reason);
  // give the sessions a moment to flush their last lines, then stop
  linger_timer.expires_after(std::chrono::seconds(1));
  linger_timer.async_wait([this](boost::system::error_code) { io.stop(); });
  if (registry.sessions().empty()) io.stop();
}

void Server::Impl::WriteOutputs() {
  if (!opt.metrics_path.empty()) {
    const RunSummary run{opt,
                         world,
                         opt.run_id,
                         end_reason,
                         registry.records(),
                         registry.ClaimedCount(),
                         started ? std::chrono::duration<double>(wall_end - run_start).count() : 0.0,
                         deliveries_at_first_goal,
                         relay.stats(),
                         relay.stored(),
                         registry.TotalStats(),
                         registry.refused(),
                         clock.lateness_ms(),
                         clock.work_ms()};
    nlohmann::json metrics = MetricsJson(run);
    if (radio.on()) {
      const RadioStats& r = radio.stats();
      metrics["radio"] = {
          {"offered", r.offered}, {"out_of_range", r.out_of_range}, {"lost", r.lost}, {"delivered", r.delivered}};
    }
    WriteJsonFile(opt.metrics_path, metrics, 2, "metrics");
  }
  if (!opt.crumbs_path.empty()) WriteJsonFile(opt.crumbs_path, CrumbsJson(LiveCrumbs()), -1, "crumbs");
}

template <typename Acceptor>
void Server::Impl::Accept(Acceptor& from) {
  from.async_accept([this, &from](boost::system::error_code ec, typename Acceptor::protocol_type::socket socket) {
    if (ended || !from.is_open()) return;
    if (ec == asio::error::no_descriptors || ec == boost::system::errc::too_many_files_open_in_system) {
      // out of descriptors: the connection stays in the backlog; retrying at once would spin
      if (!out_of_descriptors) spdlog::warn("accept: {}; retrying every {} ms", ec.message(), kAcceptBackoff.count());
      out_of_descriptors = true;
      // a timer of each acceptor's own (TCP and Unix may both wait), which End's flag stops
      auto timer = std::make_shared<asio::steady_timer>(io, kAcceptBackoff);
      timer->async_wait([this, &from, timer](boost::system::error_code e) {
        if (!e && !ended) Accept(from);
      });
      return;
    }
    if (!ec) {
      if (std::exchange(out_of_descriptors, false)) spdlog::info("accept: descriptors available again");
      SessionLimits limits{opt.max_queued_messages, opt.max_unsent_bytes, opt.rate_per_robot_hz,
                           2.0 * opt.rate_per_robot_hz, opt.join_timeout_s};
      auto session = std::make_shared<Session>(std::move(socket), *this, registry.NextId(), limits);
      if (registry.Add(session, opt.max_unjoined_per_address, kEvictableAfter))
        session->Start(HelloLine(realtime_radio ? realtime_radio->Open(session->id()) : crumb_port));
      else
        session->Refuse(ErrorCode::kServerFull, "at most " + std::to_string(opt.max_connections) + " connections");
    }
    Accept(from);
  });
}

std::optional<std::string> Server::Impl::SetPace(bool paused, double speedup) {
  if (!started || ended) return "the run is not going";
  opt.speedup = speedup;
  clock.Stop();
  if (!paused) clock.StartRealtime(world.def().physics.tick_s / opt.speedup, [this] { StepAndPublish(); });
  return std::nullopt;
}

std::string Server::Impl::HelloLine(uint16_t port) const {
  protocol::Hello h;
  h.server = "arena-server 0.1.0";
  h.capabilities = {"lockstep", "realtime", "crumbs", "laser", "multi_robot"};
  h.mode = opt.mode;
  h.tick_s = world.def().physics.tick_s;
  h.robots = world.robot_count();
  h.free_robots = registry.FreeRobots(world, kMaxFreeListed);
  h.crumb_port = port;
  h.crumb_address = opt.crumb_address;
  h.run = opt.run_id;
  return protocol::Encode(protocol::ServerMessage(h));
}

void Server::Impl::ReceiveCrumb() {
  crumb_socket.async_receive_from(asio::buffer(udp_buffer), udp_sender, [this](boost::system::error_code ec, size_t n) {
    if (ended || !crumb_socket.is_open()) return;
    if (!ec) relay.Hear(std::string_view(udp_buffer.data(), n));
    ReceiveCrumb();
  });
}

void Server::Impl::RelayHeard(int session, std::string_view payload) {
  // realtime radio: a new datagram from one connection goes on to each connection with a robot that
  // hears it, after the latency; the sender's own connection heard it on its own port already
  if (ended) return;
  const auto id = relay.Hear(payload);
  if (!id || id->sender < 0 || id->sender >= world.robot_count()) return;
  const Vec2 from = world.robot(id->sender).position_m;
  for (auto& [other, s] : registry.sessions()) {
    if (other == session || !s->joined() || s->closed()) continue;
    bool hears = false;
    for (int robot : s->robots()) hears = radio.Hears(*id, robot, from, world.robot(robot).position_m) || hears;
    if (hears) realtime_radio->Forward(other, payload, world.tick() + world.def().radio.latency_ticks);
  }
  realtime_radio->Flush(world.tick());
}

Server::Server(WorldDef world, ServerOptions options, ServerHooks hooks)
    : impl_(std::make_unique<Impl>(std::move(world), std::move(options), std::move(hooks))) {}

Server::~Server() = default;

uint16_t Server::tcp_port() const { return impl_->acceptor.local_endpoint().port(); }
uint16_t Server::udp_port() const { return impl_->crumb_port; }
const std::string& Server::unix_path() const { return impl_->opt.unix_path; }
const std::string& Server::run_id() const { return impl_->opt.run_id; }
std::string Server::viewer_url() const { return impl_->viewers ? impl_->viewers->url() : std::string(); }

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
