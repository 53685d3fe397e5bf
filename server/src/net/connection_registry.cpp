#include "connection_registry.h"

#include <algorithm>

namespace arena::net {

using protocol::ErrorCode;

namespace {

protocol::Error Refusal(ErrorCode code, std::string message, std::optional<int> robot = std::nullopt) {
  return protocol::Error{code, std::move(message), robot, false};
}

}  // namespace

ConnectionRegistry::ConnectionRegistry(int robot_count, int max_connections)
    : max_connections_(max_connections), owner_(robot_count, -1), records_(robot_count) {}

bool ConnectionRegistry::Add(std::shared_ptr<Session> session, int max_unjoined_per_address,
                             std::chrono::steady_clock::duration min_wait) {
  // only a connection that had time to join makes room: a burst of newcomers displaces nobody
  const auto before = session->connected_at() - min_wait;
  // a peer that keeps reconnecting without joining only ever displaces its own oldest attempts
  const auto unjoined_from = [&](const std::string& address) {
    return std::count_if(sessions_.begin(), sessions_.end(), [&](const auto& entry) {
      return !entry.second->joined() && entry.second->address() == address;
    });
  };
  if (unjoined_from(session->address()) >= max_unjoined_per_address) EvictOldestUnjoined(&session->address(), before);
  if (int(sessions_.size()) >= max_connections_) EvictOldestUnjoined(nullptr, before);
  if (int(sessions_.size()) >= max_connections_) {
    ++refused_;
    return false;
  }
  sessions_[session->id()] = std::move(session);
  return true;
}

void ConnectionRegistry::EvictOldestUnjoined(const std::string* address,
                                             std::chrono::steady_clock::time_point connected_before) {
  // ids grow with connection time: the first match is the oldest
  for (const auto& [id, s] : sessions_) {
    if (s->joined() || (address && s->address() != *address)) continue;
    if (s->connected_at() > connected_before) return;
    ++evicted_;
    s->SendError(ErrorCode::kNotJoined, "closed to make room: no join yet and newer connections waiting", true);
    Remove(id);
    return;
  }
}

void ConnectionRegistry::Remove(int id) {
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return;
  closed_stats_.sensor_dropped += it->second->stats().sensor_dropped;
  closed_stats_.errors_sent += it->second->stats().errors_sent;
  closed_stats_.rate_limited += it->second->stats().rate_limited;
  sessions_.erase(it);
}

Session* ConnectionRegistry::Find(int id) const {
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second.get();
}

std::optional<protocol::Error> ConnectionRegistry::Claim(int session, const protocol::Join& join, const World& world,
                                                         std::vector<int>& ids) {
  ids.clear();
  const int n = world.robot_count();
  if (join.robots) {
    for (int id : *join.robots) {
      if (id < 0 || id >= n)
        return Refusal(ErrorCode::kNoSuchRobot,
                       "robot " + std::to_string(id) + " does not exist (0.." + std::to_string(n - 1) + ")", id);
      if (owner_[id] >= 0 || world.robot(id).broken)
        return Refusal(ErrorCode::kRobotTaken,
                       "robot " + std::to_string(id) + (owner_[id] >= 0 ? " has an owner" : " is broken"), id);
    }
    ids = *join.robots;
  } else {
    const int want = join.count.value_or(1);
    for (int i = 0; i < n && int(ids.size()) < want; ++i)
      if (owner_[i] < 0 && !world.robot(i).broken) ids.push_back(i);
    if (int(ids.size()) < want) {
      const auto free = ids.size();
      ids.clear();
      return Refusal(ErrorCode::kRobotTaken,
                     "asked for " + std::to_string(want) + " robots, " + std::to_string(free) + " are free");
    }
  }
  for (int id : ids) {
    owner_[id] = session;
    records_[id].claimed = true;
    records_[id].controller = join.name;
  }
  return std::nullopt;
}

std::vector<int> ConnectionRegistry::Release(int session, std::span<const int> robots) {
  std::vector<int> freed;
  for (int robot : robots) {
    if (owner_[robot] != session) continue;
    owner_[robot] = -1;
    ++records_[robot].disconnects;
    freed.push_back(robot);
  }
  return freed;
}

size_t ConnectionRegistry::Report(int robot, const std::map<std::string, double>& values) {
  auto& report = records_[robot].report;
  size_t refused = 0;
  for (const auto& [name, value] : values) {
    // a known name is updated; a new one only while the robot is under both caps
    if (auto it = report.find(name); it != report.end()) {
      it->second = value;
    } else if (report.size() < kMaxReportNames && name.size() <= kMaxReportNameBytes) {
      report.emplace(name, value);
    } else {
      ++refused;
    }
  }
  records_[robot].report_names_dropped += refused;
  return refused;
}

std::optional<protocol::Error> ConnectionRegistry::CheckOwner(int session, bool joined, int robot) const {
  if (!joined) return Refusal(ErrorCode::kNotJoined, "send join first");
  if (robot < 0 || robot >= int(owner_.size()))
    return Refusal(ErrorCode::kNoSuchRobot, "robot " + std::to_string(robot) + " does not exist", robot);
  if (owner_[robot] != session)
    return Refusal(ErrorCode::kNotOwner, "robot " + std::to_string(robot) + " is not driven by this connection", robot);
  return std::nullopt;
}

int ConnectionRegistry::ClaimedCount() const {
  return int(std::count_if(owner_.begin(), owner_.end(), [](int o) { return o >= 0; }));
}

bool ConnectionRegistry::ClaimedEver() const {
  return std::any_of(records_.begin(), records_.end(), [](const RobotRecord& r) { return r.claimed; });
}

std::vector<int> ConnectionRegistry::FreeRobots(const World& world, size_t max) const {
  std::vector<int> free;
  for (int i = 0; i < world.robot_count() && free.size() < max; ++i)
    if (owner_[i] < 0 && !world.robot(i).broken) free.push_back(i);
  return free;
}

SessionStats ConnectionRegistry::TotalStats() const {
  SessionStats total = closed_stats_;
  for (const auto& [id, s] : sessions_) {
    total.sensor_dropped += s->stats().sensor_dropped;
    total.errors_sent += s->stats().errors_sent;
    total.rate_limited += s->stats().rate_limited;
  }
  return total;
}

}  // namespace arena::net
