#pragma once
// The C++ client library: connect to arena-server, join, read typed sensor messages, send
// demands and reports (protocol/PROTOCOL.md). Blocking, one thread, POSIX sockets: a
// controller is a plain loop.
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "arena/protocol/codec.h"
#include "arena/protocol/framer.h"
#include "arena/protocol/shared_link.h"

namespace arena::client {

/// A failure talking to the server: the protocol error code when the server sent one.
class ClientError : public std::runtime_error {
 public:
  ClientError(std::optional<protocol::ErrorCode> code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  std::optional<protocol::ErrorCode> code() const { return code_; }

 private:
  std::optional<protocol::ErrorCode> code_;
};

struct ConnectOptions {
  std::string host = "127.0.0.1";
  uint16_t port = 0;
  std::string name = "cpp-client";  ///< shown in the server's logs and metrics
  std::vector<int> robots;          ///< ids to claim; empty: claim `count` free robots
  int count = 1;
  double timeout_s = 10.0;     ///< for connecting and the handshake
  std::string unix_path = "";  ///< connect to this Unix-domain socket instead of host:port
  /// Over the Unix-domain socket, ask for the shared-memory transport (PROTOCOL.md); the socket
  /// carries the lines when the server does not grant it.
  bool shared_memory = false;
};

class Client {
 public:
  /// Connects, reads hello, joins and waits for welcome; throws ClientError.
  explicit Client(const ConnectOptions& options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const protocol::Hello& hello() const { return hello_; }
  const protocol::Welcome& welcome() const { return welcome_; }
  bool lockstep() const { return welcome_.mode == protocol::Mode::kLockstep; }
  /// Whether the lines go through shared memory (asked for, and granted by the server).
  bool shared_memory() const { return link_.has_value(); }

  /// Blocks for the next sensor message (of any owned robot); std::nullopt when the run
  /// ended or the server closed the connection. Non-fatal errors are kept in errors();
  /// a fatal error throws ClientError. timeout_s < 0 waits for ever.
  std::optional<protocol::Sensor> NextSensor(double timeout_s = -1);

  /// Sends a demand answering the sensor message of `tick`; in lockstep, `crumbs` are the
  /// datagrams this robot broadcast while handling that tick. Demands and reports are
  /// written together once no received message is left to handle (or before the client
  /// blocks): a connection driving several robots answers a tick in one write.
  void SendDemand(int robot, int64_t tick, double speed_mps, double turn_rate_radps,
                  const std::vector<protocol::CrumbDatagram>& crumbs = {});

  /// Sends controller statistics for the server's metrics (written with the next demand, or
  /// before the client blocks).
  void SendReport(int robot, const std::map<std::string, double>& values);

  /// Asks the server for datagrams UDP lost; blocks for the answer (other messages that
  /// arrive meanwhile are kept for NextSensor).
  std::vector<protocol::CrumbDatagram> Fetch(const std::vector<protocol::DatagramId>& ids, double timeout_s = 5.0);

  /// Says goodbye and closes.
  void Bye();

  /// Non-fatal errors the server sent, oldest first.
  const std::vector<protocol::Error>& errors() const { return errors_; }
  /// True once the server has closed the connection.
  bool closed() const {
    return fd_ < 0 && framer_.pending() == 0 && backlog_.empty() && !(link_ && link_->HasIncoming());
  }
  /// Server messages of types this build does not know (a newer MINOR version), skipped.
  uint64_t unknown_messages() const { return unknown_messages_; }
  /// Why the run ended, once it has.
  const std::optional<protocol::End>& end() const { return end_; }

  /// Sends one raw line (for conformance tests of the server).
  void SendRaw(const std::string& line);
  /// Blocks for the next server message of any type; std::nullopt on close or timeout.
  std::optional<protocol::ServerMessage> NextMessage(double timeout_s = -1);

 private:
  using Clock = std::chrono::steady_clock;
  std::optional<protocol::ServerMessage> ReadMessage(double timeout_s);
  ssize_t ReceiveFromSocket(char* buffer, size_t size);
  // the shared-memory transport
  void AttachLink();
  bool ReadLink(char* buffer, size_t size);
  bool SpinForLink(Clock::time_point deadline) const;
  void FlushToLink();
  void WaitForDoorbell();
  void RingDoorbell();
  void Queue(const std::string& line);  // written by the next Flush
  void Flush();
  void FlushUnlessMoreToRead();

  int fd_ = -1;
  protocol::LineFramer framer_;
  std::deque<protocol::ServerMessage> backlog_;
  protocol::Hello hello_;
  protocol::Welcome welcome_;
  std::vector<protocol::Error> errors_;
  std::optional<protocol::End> end_;
  std::string out_, unsent_;
  uint64_t unknown_messages_ = 0;
  int received_fd_ = -1;  // a descriptor the server sent (the shared-memory region)
  std::optional<protocol::SharedLink> link_;
};

/// Where to find a server: "HOST:PORT", "unix:PATH", "shm:PATH", or the first line arena-server prints
/// (its unix=PATH when it has one, else its tcp=HOST:PORT).
struct ServerAddress {
  std::string host;
  uint16_t port = 0;
  std::string unix_path = "";  ///< non-empty: a Unix-domain socket
  bool shared_memory = false;  ///< "shm:PATH": the Unix-domain socket at PATH, lines through shared memory
};
ServerAddress ParseAddress(const std::string& text);

}  // namespace arena::client
