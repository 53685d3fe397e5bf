#pragma once
// One connection to a controller (TCP or a Unix-domain socket): line framing in, a bounded queue out. A session knows
// nothing of the simulation; it hands decoded messages to its SessionHost (the Server).
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on
#include <array>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arena/protocol/codec.h"
#include "arena/protocol/framer.h"
#include "arena/protocol/shared_link.h"

namespace arena::net {

class Session;

/// What a session reports to the server.
class SessionHost {
 public:
  virtual ~SessionHost() = default;
  virtual void OnMessage(Session& session, protocol::ClientMessage message) = 0;
  virtual void OnClosed(Session& session) = 0;
  /// The clock the message rate is counted in: simulated seconds (PROTOCOL.md, limits).
  virtual double RateClockSeconds() const = 0;
};

struct SessionLimits {
  size_t max_queued_messages = 64;            ///< per robot: beyond this the oldest sensor messages are dropped
  size_t max_unsent_bytes = size_t(4) << 20;  ///< beyond this the session is closed
  double rate_per_robot_hz = 100.0;           ///< sustained client messages per robot per simulated second
  double burst_per_robot = 200.0;             ///< token-bucket depth per robot
  double join_timeout_s = 10.0;               ///< a connection must join within this
};

/// Counters a session keeps for the metrics.
struct SessionStats {
  uint64_t messages_in = 0, messages_out = 0;
  uint64_t sensor_dropped = 0;  ///< stale sensor messages dropped for a slow reader
  uint64_t errors_sent = 0;
  uint64_t rate_limited = 0;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(boost::asio::ip::tcp::socket socket, SessionHost& host, int id, SessionLimits limits);
  /// A Unix-domain connection: its address is "unix" (one host, like loopback TCP).
  Session(boost::asio::local::stream_protocol::socket socket, SessionHost& host, int id, SessionLimits limits);

  /// Starts reading and the join timer; `greeting` is sent first.
  void Start(std::string greeting);

  /// Refuses the connection: sends one fatal error (no hello) and closes.
  void Refuse(protocol::ErrorCode code, std::string message);

  /// Queues a line; droppable lines (sensor messages) are dropped oldest-first when the
  /// peer reads too slowly. With write = false the line waits for Flush (or the next Send):
  /// a tick's lines for several robots go out in one write.
  void Send(std::string line, bool droppable = false, bool write = true);

  /// Writes what Send queued without writing.
  void Flush() { Write(); }

  /// Sends a typed error; a fatal one closes the session once it is written.
  void SendError(protocol::ErrorCode code, std::string message, bool fatal, std::optional<int> robot = std::nullopt);

  /// Closes the connection after what is queued has been written.
  void CloseAfterWrite();

  /// Closes at once.
  void Close();

  int id() const { return id_; }
  bool joined() const { return joined_; }
  /// Whether the peer said `bye` before its connection closed.
  bool said_bye() const { return said_bye_; }
  /// Records the peer's `bye`; the session closes once its queued lines are written.
  void SayBye() {
    said_bye_ = true;
    CloseAfterWrite();
  }
  bool closed() const { return closed_; }
  const std::string& name() const { return name_; }
  const std::vector<int>& robots() const { return robots_; }
  const SessionStats& stats() const { return stats_; }
  std::string peer() const { return peer_; }
  /// The peer's IP address without the port ("?" when unknown).
  const std::string& address() const { return address_; }
  /// When the connection was accepted.
  std::chrono::steady_clock::time_point connected_at() const { return connected_at_; }

  /// Records a successful join.
  void SetJoined(std::string name, std::vector<int> robots);

  /// Whether the shared-memory transport can start now: a Unix-domain connection with nothing
  /// queued or being written.
  bool CanShareMemory() const;
  /// Starts the shared-memory transport: sends `welcome` with the region's descriptor attached;
  /// from then on lines go through the region and the socket carries doorbells. False (nothing
  /// sent) when the OS gives no region.
  bool StartSharedMemory(const std::string& welcome);
  bool shared_memory() const { return link_.has_value(); }
  /// Handles what the region holds from the peer; whether there was anything.
  bool PollLink();
  /// Polling: the server reads the region in a loop and the peer need not ring; not polling:
  /// the server sleeps and the peer rings after it writes.
  void SetPolling(bool polling);

 private:
  struct Accepted {
    boost::asio::generic::stream_protocol::socket socket;
    std::string address, peer;
  };
  static Accepted FromTcp(boost::asio::ip::tcp::socket socket);
  Session(Accepted accepted, SessionHost& host, int id, SessionLimits limits);
  void Read();
  void HandleBytes(std::string_view bytes);
  void HandleLines(std::string_view bytes);
  void Write();
  void WriteToLink();
  void CloseSoon();
  void PollSoon();
  void CloseBrokenLink();
  void RingDoorbell();
  bool TakeToken();

  boost::asio::generic::stream_protocol::socket socket_;
  boost::asio::steady_timer join_timer_;
  SessionHost& host_;
  int id_;
  SessionLimits limits_;
  protocol::LineFramer framer_;
  std::array<char, 16384> read_buffer_;
  struct Outgoing {
    std::string bytes;
    bool droppable;
  };
  std::deque<Outgoing> queue_;
  size_t queued_bytes_ = 0;
  std::string writing_;
  bool write_in_flight_ = false;
  bool close_after_write_ = false;
  bool closed_ = false;
  bool joined_ = false;
  bool said_bye_ = false;
  std::string name_;
  std::vector<int> robots_;
  std::string peer_;
  std::string address_;
  std::chrono::steady_clock::time_point connected_at_ = std::chrono::steady_clock::now();
  double tokens_ = 0;
  double last_refill_s_ = 0.0;
  SessionStats stats_;
  bool unix_ = false;
  std::optional<protocol::SharedLink> link_;
  std::array<char, 65536> link_buffer_;
};

}  // namespace arena::net
