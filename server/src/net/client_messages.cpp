// What the server does with each message a controller sends, and with a closed connection.
#include <spdlog/spdlog.h>

#include "arena/protocol/codec.h"
#include "sensor_message.h"
#include "server_impl.h"

namespace arena::net {

namespace asio = boost::asio;
using protocol::ErrorCode;
using protocol::Mode;

void Server::Impl::OnMessage(Session& session, protocol::ClientMessage message) {
  std::visit([&](auto& m) { Handle(session, m); }, message);
}

void Server::Impl::Handle(Session& s, protocol::Join& join) {
  if (s.joined()) return s.SendError(ErrorCode::kAlreadyJoined, "this connection has joined already", false);
  const auto version = protocol::ParseVersion(join.protocol);
  if (!version || !protocol::IsCompatible(*version))
    return s.SendError(ErrorCode::kVersionMismatch,
                       "server speaks protocol " + std::string(protocol::kVersion) + ", client " + join.protocol, true);
  if (started && opt.mode == Mode::kLockstep)
    return s.SendError(ErrorCode::kRobotTaken, "this lockstep run has started: no more joins", false);
  std::vector<int> ids;
  if (auto refused = registry.Claim(s.id(), join, world, ids))
    return s.SendError(refused->code, std::move(refused->message), false, refused->robot);
  s.SetJoined(join.name, ids);
  protocol::Welcome w{
      ids, opt.mode, world.tick(), opt.run_id, opt.mode == Mode::kLockstep ? opt.deadline_s : 0.0, relay.crumb_key(),
      ""};
  // the shared-memory transport when asked for and possible; else the socket, which the welcome says by omission
  bool shared = false;
  if (join.transport == "shm" && s.CanShareMemory()) {
    w.transport = "shm";
    shared = s.StartSharedMemory(protocol::Encode(protocol::ServerMessage(w)));
    if (!shared) w.transport.clear();
  }
  if (!shared) s.Send(protocol::Encode(protocol::ServerMessage(w)));
  if (s.shared_memory()) ++shared_links;
  spdlog::info("session {} ({}) '{}' drives {} robot(s){}", s.id(), s.peer(), join.name, ids.size(),
               shared ? " over shared memory" : "");
  if (!started) {
    if (registry.ClaimedCount() >= opt.wait_for) StartTicks();
  } else {  // realtime: the robot is live at once
    std::string line;
    for (int id : ids) protocol::EncodeSensor(MakeSensor(world, id, opt.mode, DueFor(id)), line);
    s.Send(line, true);
  }
}

bool Server::Impl::CheckOwner(Session& s, int robot) {
  auto refused = registry.CheckOwner(s.id(), s.joined(), robot);
  if (refused) s.SendError(refused->code, std::move(refused->message), false, refused->robot);
  return !refused;
}

void Server::Impl::Handle(Session& s, protocol::Demand& d) {
  if (!CheckOwner(s, d.robot)) return;
  if (world.robot(d.robot).broken)
    return s.SendError(ErrorCode::kNotOwner, "robot " + std::to_string(d.robot) + " is broken", false, d.robot);
  if (opt.mode == Mode::kRealtime) {
    if (world.robot(d.robot).failed) return RefuseFailed(s, d.robot);
    world.SetDemand(d.robot, d.speed_mps, d.turn_rate_radps);  // latest wins; clamped
    return;
  }
  // lockstep: the demand must answer the tick being waited for
  if (!started || d.tick < world.tick() || !barrier.awaiting(d.robot)) {
    if (started && d.tick == world.tick())
      return s.SendError(ErrorCode::kStaleTick,
                         "robot " + std::to_string(d.robot) + " already answered tick " + std::to_string(d.tick), false,
                         d.robot);
    return s.SendError(
        ErrorCode::kStaleTick,
        "demand for tick " + std::to_string(d.tick) + ", the server waits for " + std::to_string(world.tick()), false,
        d.robot);
  }
  if (d.tick > world.tick())
    return s.SendError(
        ErrorCode::kBadField,
        "demand.tick " + std::to_string(d.tick) + " is in the future (now " + std::to_string(world.tick()) + ")", false,
        d.robot);
  if (world.robot(d.robot).failed) {
    // the demand still answers the tick, so the controller stays in step for a repair; its
    // speeds and crumb copies are dropped (a failed robot neither moves nor announces)
    RefuseFailed(s, d.robot);
    if (barrier.Answer(d.robot, 0.0, 0.0)) AdvanceWhenAnswered();
    return;
  }
  if (d.crumbs) relay.Announce(d.robot, std::move(*d.crumbs));
  if (barrier.Answer(d.robot, d.speed_mps, d.turn_rate_radps)) AdvanceWhenAnswered();
}

void Server::Impl::RefuseFailed(Session& s, int robot) {
  s.SendError(ErrorCode::kRobotFailed, "robot " + std::to_string(robot) + " has failed: its demand is refused", false,
              robot);
}

void Server::Impl::Handle(Session& s, protocol::Fetch& f) {
  if (!s.joined()) return s.SendError(ErrorCode::kNotJoined, "send join first", false);
  s.Send(protocol::Encode(protocol::ServerMessage(relay.Fetch(f.ids))));
}

void Server::Impl::Handle(Session& s, protocol::Report& r) {
  if (!CheckOwner(s, r.robot)) return;
  if (const size_t refused = registry.Report(r.robot, r.values))
    s.SendError(ErrorCode::kBadField,
                fmt::format("report: {} new value name(s) dropped (at most {} names of at most {} bytes per robot)",
                            refused, kMaxReportNames, kMaxReportNameBytes),
                false, r.robot);
}

void Server::Impl::Handle(Session& s, protocol::Bye&) { s.SayBye(); }

void Server::Impl::OnClosed(Session& s) {
  if (realtime_radio) realtime_radio->Close(s.id());
  for (int robot : registry.Release(s.id(), s.robots())) {
    if (ended) continue;
    if (opt.mode == Mode::kLockstep && started) {
      Break(robot, s.said_bye() ? "bye" : "disconnect");
    } else {
      world.SetDemand(robot, 0.0, 0.0);  // realtime: the robot waits for a new owner
      spdlog::info("robot {} free again: its controller disconnected", robot);
    }
  }
  asio::post(io, [this, id = s.id()] {
    registry.Remove(id);
    if (ended && registry.sessions().empty()) io.stop();
  });
  if (opt.mode == Mode::kLockstep && started && !ended && barrier.awaiting_count() == 0) AdvanceWhenAnswered();
}

}  // namespace arena::net
