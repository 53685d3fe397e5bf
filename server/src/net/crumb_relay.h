#pragma once
// The server's side of the crumb channel (PROTOCOL.md, sections 9 and 10): every datagram of
// the run kept once by id, the lockstep due sets announced with demands, fetch replies, and
// the crumbs alive for the pictures.
#include <cstdint>
#include <list>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "arena/core/canvas.h"
#include "arena/protocol/crumbs.h"
#include "arena/protocol/messages.h"

namespace arena::net {

/// Counters the relay keeps for the metrics.
struct CrumbStats {
  uint64_t datagrams_heard = 0;  ///< well-formed datagrams of this run heard on UDP
  uint64_t crumbs = 0;           ///< crumbs in the stored datagrams
  uint64_t unauthenticated = 0;  ///< UDP payloads without a valid mac under the run's crumb key
  uint64_t malformed = 0;        ///< signed UDP payloads that did not decode
  uint64_t foreign = 0;          ///< datagrams of another run
  uint64_t rejected_copies = 0;  ///< announced copies refused (wrong run or sender, announced twice)
  uint64_t overruled = 0;        ///< datagrams heard by UDP replaced by the owner's different announced copy
  uint64_t fetches = 0;          ///< fetch requests answered
  uint64_t expired = 0;          ///< datagrams forgotten once their crumbs had evaporated
  uint64_t evicted = 0;          ///< datagrams forgotten, oldest first, to stay under the cap
};

/// Datagrams a run holds at once by default; beyond it the oldest is forgotten.
inline constexpr size_t kMaxStoredDatagrams = 16384;

class CrumbRelay {
 public:
  /// A relay for run_id whose datagrams are signed with crumb_key (64 hex digits; NewCrumbKey() when empty).
  explicit CrumbRelay(std::string run_id, size_t max_stored = kMaxStoredDatagrams, std::string crumb_key = {});

  /// The run's secret crumb key, given to joined clients only (in welcome).
  const std::string& crumb_key() const { return crumb_key_; }

  /// Forgets the datagrams whose crumbs, and arrival, are more than lifetime_s older than now_s.
  void Expire(double now_s, double lifetime_s);

  /// Takes one UDP payload: stored if it is a well-formed datagram of this run signed with the crumb key, else
  /// counted. Returns the datagram's id when it was new.
  std::optional<protocol::DatagramId> Hear(std::string_view payload);

  /// Takes the copies a lockstep demand of robot announces: each becomes due next tick unless it names
  /// another run or sender or was announced before; it replaces a different copy heard by UDP.
  void Announce(int robot, std::vector<protocol::CrumbDatagram> copies);

  /// Makes the datagrams announced since the last call due, in canonical (id) order.
  void AdvanceDue();

  /// The datagrams due this tick, in canonical order.
  std::span<const protocol::DatagramId> due() const { return due_now_; }

  /// As many of the requested datagrams as fit in one line; the client asks again for the rest.
  protocol::Datagrams Fetch(std::span<const protocol::DatagramId> ids);

  /// Called as the sensor messages of time now_s go out: the datagrams stored since the last call
  /// reach the controllers' global lists now.
  void Published(double now_s);

  /// The crumbs on the controllers' global lists after the last Published(): received, and not yet
  /// lifetime_s old (counted from their receipt, or with from_drop from their drop; paper, section 4).
  /// Valid until the next call.
  std::span<const CrumbMark> LiveCrumbs(double lifetime_s, bool from_drop = false);

  size_t stored() const { return store_.size(); }
  const CrumbStats& stats() const { return stats_; }

 private:
  void Store(protocol::CrumbDatagram datagram);
  void Forget(const protocol::DatagramId& id);

  struct Kept {
    protocol::CrumbDatagram datagram;
    std::list<protocol::DatagramId>::iterator arrival;
    std::multimap<double, protocol::DatagramId>::iterator expiry;
    std::optional<double> received_s;  // when the controllers got it (Published)
  };
  std::string run_id_;
  size_t max_stored_;
  std::string crumb_key_;
  double now_s_ = 0.0;
  double published_s_ = -1e300;
  std::vector<protocol::DatagramId> unpublished_;
  std::map<protocol::DatagramId, Kept> store_;
  std::list<protocol::DatagramId> arrivals_;              // oldest first: the order crumbs are drawn and evicted in
  std::multimap<double, protocol::DatagramId> expiries_;  // newest of (crumb times, arrival, receipt) -> id
  std::set<protocol::DatagramId> announced_;
  std::vector<protocol::DatagramId> due_now_, due_next_;
  std::vector<CrumbMark> live_marks_;
  CrumbStats stats_;
};

}  // namespace arena::net
