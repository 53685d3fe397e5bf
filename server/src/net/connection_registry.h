#pragma once
// Who is connected and who drives which robot (PROTOCOL.md, join): the open sessions, the
// owner of each robot, the claims a join makes, the robots freed when a connection closes,
// and what the metrics say about each robot.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "arena/core/world.h"
#include "arena/protocol/messages.h"
#include "session.h"

namespace arena::net {

/// What the metrics say about one robot.
struct RobotRecord {
  std::string controller;  ///< name given in join
  bool claimed = false;    ///< claimed at least once
  std::optional<int64_t> broken_tick;
  std::string broken_reason;  ///< "deadline", "bye" or "disconnect"
  int disconnects = 0;
  std::map<std::string, double> report;
  uint64_t report_names_dropped = 0;  ///< new names refused because of the caps below
};

/// Distinct report value names kept per robot (PROTOCOL.md, section 11).
inline constexpr size_t kMaxReportNames = 64;
/// Longest report value name kept, bytes.
inline constexpr size_t kMaxReportNameBytes = 64;

class ConnectionRegistry {
 public:
  ConnectionRegistry(int robot_count, int max_connections);

  /// A fresh session id.
  int NextId() { return next_id_++; }

  /// Keeps session open, first closing the oldest connection that has not joined after min_wait
  /// when session's address already holds max_unjoined_per_address such, or when max_connections
  /// are open; false (counted as refused) when it is still full.
  bool Add(std::shared_ptr<Session> session, int max_unjoined_per_address,
           std::chrono::steady_clock::duration min_wait);

  /// Forgets a closed session, keeping its counters for the metrics.
  void Remove(int id);

  /// The open session with this id, or null.
  Session* Find(int id) const;

  /// Open sessions by id (ascending: the order sensor messages are sent in).
  const std::map<int, std::shared_ptr<Session>>& sessions() const { return sessions_; }

  /// Picks the robots a join asks for (its ids, or the first count free ones) and gives them
  /// to session; on refusal returns the error and claims nothing.
  std::optional<protocol::Error> Claim(int session, const protocol::Join& join, const World& world,
                                       std::vector<int>& ids);

  /// Frees those of robots that session owns; returns them.
  std::vector<int> Release(int session, std::span<const int> robots);

  /// Keeps robot's reported values, newest wins; returns how many new names the caps refused.
  size_t Report(int robot, const std::map<std::string, double>& values);

  /// The error for a message about robot from session (not joined, no such robot, not the owner), if any.
  std::optional<protocol::Error> CheckOwner(int session, bool joined, int robot) const;

  /// The session driving robot, or -1.
  int owner(int robot) const { return owner_[robot]; }
  /// Robots that have an owner now.
  int ClaimedCount() const;
  /// Whether any robot was ever claimed.
  bool ClaimedEver() const;
  /// Up to max robots that are free and not broken, ascending.
  std::vector<int> FreeRobots(const World& world, size_t max) const;

  RobotRecord& record(int robot) { return records_[robot]; }
  std::span<const RobotRecord> records() const { return records_; }
  uint64_t refused() const { return refused_; }
  /// Connections closed to make room for newer ones.
  uint64_t evicted() const { return evicted_; }
  /// Counters of every session, open and closed.
  SessionStats TotalStats() const;

 private:
  int max_connections_;
  int next_id_ = 0;
  std::map<int, std::shared_ptr<Session>> sessions_;
  std::vector<int> owner_;  // robot -> session id, -1 when free
  std::vector<RobotRecord> records_;
  void EvictOldestUnjoined(const std::string* address, std::chrono::steady_clock::time_point connected_before);

  uint64_t refused_ = 0, evicted_ = 0;
  SessionStats closed_stats_;
};

}  // namespace arena::net
