#pragma once
// Server's parts and the state of the run they share; server.cpp runs the run (start, ticks,
// end), client_messages.cpp answers what controllers send.
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <array>
#include <chrono>
#include <optional>
#include <span>
#include <string>

#include "arena/core/world.h"
#include "arena/net/server.h"
#include "connection_registry.h"
#include "crumb_relay.h"
#include "lockstep_barrier.h"
#include "radio_model.h"
#include "realtime_radio.h"
#include "session.h"
#include "tick_clock.h"
#include "viewer_hub.h"

namespace arena::net {

// the composition: the run's life (start, ticks, end) and the dispatch of client messages
// to the parts that own them
struct Server::Impl : SessionHost {
  using Clock = std::chrono::steady_clock;

  Impl(WorldDef def, ServerOptions options, ServerHooks hooks);

  // the run (server.cpp)
  void Begin();
  void StartTicks();
  void AwaitDemands();
  void PollLinks(int64_t tick, Clock::time_point until);
  void SetLinksPolling(bool polling);
  void AdvanceWhenAnswered();
  void Advance();
  void StepAndPublish();
  void PrintProgress();
  void Publish();
  std::span<const CrumbMark> LiveCrumbs();
  void Break(int robot, const std::string& reason);
  void End(const std::string& reason);
  void WriteOutputs();
  template <typename Acceptor>
  void Accept(Acceptor& from);
  std::string HelloLine(uint16_t crumb_port) const;
  void ReceiveCrumb();
  void RelayHeard(int session, std::string_view payload);

  // client messages (client_messages.cpp)
  void OnMessage(Session& session, protocol::ClientMessage message) override;
  void OnClosed(Session& s) override;
  double RateClockSeconds() const override { return world.time_s(); }
  void Handle(Session& s, protocol::Join& join);
  void Handle(Session& s, protocol::Demand& d);
  void Handle(Session& s, protocol::Fetch& f);
  void Handle(Session& s, protocol::Report& r);
  void Handle(Session& s, protocol::Bye&);
  bool CheckOwner(Session& s, int robot);
  // the datagrams robot applies this tick: all announced ones, or with the radio model those that reach it
  std::span<const protocol::DatagramId> DueFor(int robot) const { return radio.on() ? radio.due(robot) : relay.due(); }
  void RefuseFailed(Session& s, int robot);

  static constexpr size_t kMaxFreeListed = 1000;
  static constexpr std::chrono::milliseconds kAcceptBackoff{100};  // wait when out of descriptors
  static constexpr std::chrono::seconds kEvictableAfter{1};        // an unjoined connection this old may make room
  bool out_of_descriptors = false;
  boost::asio::io_context io;
  World world;
  ServerOptions opt;  // run_id filled in, wait_for clamped to the robot count
  ServerHooks hooks;
  boost::asio::ip::tcp::acceptor acceptor;
  boost::asio::local::stream_protocol::acceptor unix_acceptor;
  boost::asio::ip::udp::socket crumb_socket;
  boost::asio::signal_set signals;
  boost::asio::steady_timer start_timer, linger_timer;
  TickClock clock;
  LockstepBarrier barrier;
  ConnectionRegistry registry;
  CrumbRelay relay;
  RadioModel radio;
  std::unique_ptr<RealtimeRadio> realtime_radio;  // realtime with the radio model: a crumb port per connection
  bool started = false, ended = false;
  int shared_links = 0;  // connections that joined over shared memory
  std::string end_reason;
  Clock::time_point run_start, wall_end;
  std::optional<int> deliveries_at_first_goal;
  boost::asio::ip::udp::endpoint udp_sender;
  std::array<char, 65536> udp_buffer;
  uint16_t crumb_port = 0;  // the bound UDP port (kept: the socket closes at the end)

  std::unique_ptr<ViewerHub> viewers;  // browser viewer and recording, when asked for
  std::optional<std::string> SetPace(bool paused, double speedup);
};

}  // namespace arena::net
