#pragma once
// The crumb channel (PROTOCOL.md): UDP broadcast datagrams between controller processes,
// and the inbox that makes lockstep runs exact (apply only what the server announced, in
// its order, fetching what UDP lost).
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "arena/client/client.h"
#include "arena/protocol/crumbs.h"

namespace arena::client {

struct CrumbStats {
  uint64_t datagrams_sent = 0, crumbs_sent = 0;
  uint64_t datagrams_received = 0, crumbs_received = 0;
  uint64_t malformed = 0, foreign = 0, fetched = 0;
  uint64_t unauthenticated = 0;  ///< payloads without a valid mac under the run's crumb key: dropped
  uint64_t disputed = 0;         ///< ids received with two different copies: the server's copy is fetched
  uint64_t held_dropped = 0;     ///< unannounced datagrams dropped to stay under kMaxHeldDatagrams
};

/// Received datagrams an inbox holds at most before they are announced; beyond it the smallest id is dropped.
inline constexpr size_t kMaxHeldDatagrams = 4096;

class CrumbChannel {
 public:
  /// Binds 0.0.0.0:port (SO_REUSEADDR, so every controller on the host shares it) and sends to
  /// broadcast_address:port, signing with crumb_key; unsigned datagrams and other runs' are dropped. Throws
  /// ClientError.
  CrumbChannel(uint16_t port, const std::string& broadcast_address, std::string run, std::string crumb_key);
  ~CrumbChannel();
  CrumbChannel(const CrumbChannel&) = delete;
  CrumbChannel& operator=(const CrumbChannel&) = delete;

  /// Broadcasts a crumb list (chunked into datagrams); returns the datagrams sent.
  std::vector<protocol::CrumbDatagram> Broadcast(int sender, const std::vector<protocol::Crumb>& crumbs);

  /// Every valid datagram of this run received so far and not yet taken (never blocks).
  std::vector<protocol::CrumbDatagram> Drain();

  /// Waits up to timeout_s for at least one datagram to be readable.
  bool Wait(double timeout_s);

  const CrumbStats& stats() const { return stats_; }
  CrumbStats& stats() { return stats_; }
  const std::string& run() const { return run_; }

 private:
  int fd_ = -1;
  uint16_t port_;
  std::string address_;
  std::string run_;
  std::string crumb_key_;
  // per sender: a robot's datagram ids do not depend on which robots share its process
  std::map<int, uint32_t> next_seq_;
  CrumbStats stats_;
};

/// Hands a controller the datagrams to apply at each tick. Realtime: whatever has arrived.
/// Lockstep: exactly the datagrams in the sensor message's crumbs_due, in that order,
/// waiting briefly for late ones and fetching the rest from the server. One inbox per
/// process: the sensor messages of one tick (several robots) all get that tick's datagrams.
class CrumbInbox {
 public:
  CrumbInbox(CrumbChannel& channel, Client& client, size_t max_held = kMaxHeldDatagrams)
      : channel_(channel), client_(client), max_held_(max_held) {}

  /// The datagrams to apply before handling this sensor message.
  std::vector<protocol::CrumbDatagram> Collect(const protocol::Sensor& sensor);

 private:
  void Absorb();
  CrumbChannel& channel_;
  Client& client_;
  size_t max_held_;
  std::map<protocol::DatagramId, protocol::CrumbDatagram> held_;
  std::set<protocol::DatagramId> disputed_;  // lockstep: held, but a different copy came too
  std::set<protocol::DatagramId> applied_;   // lockstep: each datagram is applied once
  int64_t last_tick_ = -1;
  std::vector<protocol::CrumbDatagram> last_;
};

}  // namespace arena::client
