#pragma once
// arena-server's engine: one world, controllers over TCP (JSON Lines, protocol/PROTOCOL.md),
// the UDP crumb channel, realtime or lockstep ticks, and a metrics file at the end.
// Single-threaded: everything runs on one Boost.Asio io_context.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "arena/core/canvas.h"
#include "arena/core/world_def.h"
#include "arena/protocol/messages.h"

namespace arena::net {

struct ServerOptions {
  std::string host = "127.0.0.1";                 ///< listen address: loopback unless told otherwise
  uint16_t port = 0;                              ///< TCP port; 0 picks a free one
  uint16_t crumb_port = 0;                        ///< UDP crumb channel port; 0 picks a free one
  std::string crumb_address = "127.255.255.255";  ///< broadcast address controllers send to
  protocol::Mode mode = protocol::Mode::kLockstep;
  double speedup = 1.0;  ///< realtime: simulated seconds per wall second
  uint64_t seed = 1;
  std::string world_name;             ///< for the metrics (the world file's path)
  double time_limit_s = 0.0;          ///< end after this much simulated time; 0 = no limit
  double goal_window_s = -1.0;        ///< end this long after the first robot reaches the goal; < 0 = never
  double deadline_s = 5.0;            ///< lockstep: wall seconds a robot may take to answer a tick
  int wait_for = -1;                  ///< start once this many robots are claimed; -1 = all
  double start_timeout_s = 60.0;      ///< start anyway after this long waiting for joins
  int max_connections = 64;           ///< at the cap, the oldest connection unjoined for 1 s makes room
  int max_unjoined_per_address = 16;  ///< unjoined connections per peer address before the oldest makes room
  double crumb_lifetime_s = 20.0;  ///< how long received crumbs are drawn and their datagrams kept (paper, section 4)
  bool crumb_lifetime_from_drop = false;  ///< the lifetime counts from the drop, not the receipt (as the controllers')
  size_t max_stored_datagrams = 16384;    ///< crumb datagrams held at once; beyond it the oldest is forgotten
  std::string metrics_path;               ///< JSON metrics, written at the end whatever the reason
  std::string crumbs_path;                ///< JSON [[x_m, y_m, heading_rad], ...] of the crumbs alive at the end
  double progress_every_s = 0.0;          ///< print "progress t=... deliveries=..." on stdout this often (simulated s)
  std::string run_id;                     ///< run id carried by crumb datagrams; empty = random
  size_t max_queued_messages = 64;
  size_t max_unsent_bytes = size_t(4) << 20;
  double rate_per_robot_hz = 100.0;
  double join_timeout_s = 10.0;
  std::string unix_path;  ///< also listen on this Unix-domain socket (replacing a stale file); empty = TCP only
  int viewer_port = -1;   ///< browser viewer's HTTP/WebSocket port (docs/viewer.md); -1 = none, 0 = any
  std::string viewer_host = "127.0.0.1";  ///< the viewer's listen address: loopback unless told otherwise
  bool viewer_control = false;            ///< viewers may pause and change the speed of a realtime run
  std::string viewer_web_dir;             ///< the page's files (server/web)
  std::string record_path;                ///< recording of every tick (docs/recording.md); empty = none
};

/// Pictures are drawn by the caller (arena::render stays out of arena::net): called with the
/// world and the crumbs alive on the global list after every tick, and once at the end.
struct ServerHooks {
  std::function<void(const World&, std::span<const CrumbMark>)> on_tick;
  std::function<void(const World&, std::span<const CrumbMark>)> on_end;
};

class Server {
 public:
  /// Builds the world and binds the sockets; throws on a bad world or a port in use.
  Server(WorldDef world, ServerOptions options, ServerHooks hooks = {});
  ~Server();

  uint16_t tcp_port() const;
  uint16_t udp_port() const;
  /// The Unix-domain socket's path, or empty.
  const std::string& unix_path() const;
  const std::string& run_id() const;
  /// The browser viewer's address ("http://HOST:PORT/"), empty without --viewer.
  std::string viewer_url() const;

  /// Serves until an end condition, a signal (SIGINT, SIGTERM) or Stop(); writes the
  /// screenshot, video and metrics; returns the end reason.
  std::string Run();

  /// Ends the run from any thread.
  void Stop(const std::string& reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arena::net
