#include "crumb_relay.h"

#include <algorithm>

#include "arena/protocol/codec.h"

namespace arena::net {

CrumbRelay::CrumbRelay(std::string run_id, size_t max_stored, std::string crumb_key)
    : run_id_(std::move(run_id)),
      max_stored_(std::max<size_t>(1, max_stored)),
      crumb_key_(crumb_key.empty() ? protocol::NewCrumbKey() : std::move(crumb_key)) {}

void CrumbRelay::Expire(double now_s, double lifetime_s) {
  now_s_ = now_s;
  // a datagram lives as long as its newest crumb, and at least lifetime_s after it arrived, so
  // one announced this tick can still be fetched
  const double oldest = now_s - lifetime_s;
  while (!expiries_.empty() && expiries_.begin()->first < oldest) {
    const auto id = expiries_.begin()->second;
    Forget(id);
    ++stats_.expired;
  }
}

void CrumbRelay::Forget(const protocol::DatagramId& id) {
  const auto it = store_.find(id);
  arrivals_.erase(it->second.arrival);
  expiries_.erase(it->second.expiry);
  announced_.erase(id);
  store_.erase(it);
}

std::optional<protocol::DatagramId> CrumbRelay::Hear(std::string_view payload) {
  // only joined clients hold the key: anything else on the port is dropped unread
  const auto signed_text = protocol::VerifyDatagram(payload, crumb_key_);
  if (!signed_text) {
    ++stats_.unauthenticated;
    return std::nullopt;
  }
  auto decoded = protocol::DecodeDatagram(*signed_text);
  if (!decoded) {
    ++stats_.malformed;
  } else if (decoded.value().run != run_id_) {
    ++stats_.foreign;
  } else {
    ++stats_.datagrams_heard;
    const auto id = protocol::IdOf(decoded.value());
    if (!store_.count(id)) {
      Store(std::move(decoded).value());
      return id;
    }
  }
  return std::nullopt;
}

void CrumbRelay::Announce(int robot, std::vector<protocol::CrumbDatagram> copies) {
  for (auto& datagram : copies) {
    // each id is announced once, by its owner, whose copy is the datagram: a different one
    // heard by UDP (sent by another holder of the key) is forgotten
    const auto id = protocol::IdOf(datagram);
    if (datagram.run != run_id_ || datagram.sender != robot || announced_.count(id)) {
      ++stats_.rejected_copies;
      continue;
    }
    if (const auto stored = store_.find(id); stored != store_.end() && !(stored->second.datagram == datagram)) {
      Forget(id);
      ++stats_.overruled;
    }
    announced_.insert(id);
    due_next_.push_back(id);
    Store(std::move(datagram));
  }
}

void CrumbRelay::AdvanceDue() {
  // every controller applies the announced datagrams in one canonical order
  due_now_.assign(due_next_.begin(), due_next_.end());
  std::sort(due_now_.begin(), due_now_.end());
  due_next_.clear();
}

protocol::Datagrams CrumbRelay::Fetch(std::span<const protocol::DatagramId> ids) {
  protocol::Datagrams reply;
  size_t bytes = 64;
  for (const auto& id : ids)
    if (auto it = store_.find(id); it != store_.end()) {
      bytes += protocol::EncodeDatagram(it->second.datagram).size() + 1;
      if (bytes > protocol::kMaxLineBytes) break;
      reply.items.push_back(it->second.datagram);
    }
  ++stats_.fetches;
  return reply;
}

void CrumbRelay::Store(protocol::CrumbDatagram datagram) {
  const auto id = protocol::IdOf(datagram);
  if (store_.count(id)) return;
  if (store_.size() >= max_stored_) {
    Forget(arrivals_.front());
    ++stats_.evicted;
  }
  stats_.crumbs += datagram.crumbs.size();
  double newest_s = now_s_;
  for (const auto& c : datagram.crumbs) newest_s = std::max(newest_s, c.time_s);
  const auto arrival = arrivals_.insert(arrivals_.end(), id);
  const auto expiry = expiries_.emplace(newest_s, id);
  store_.emplace(id, Kept{std::move(datagram), arrival, expiry, std::nullopt});
  unpublished_.push_back(id);
}

void CrumbRelay::Published(double now_s) {
  published_s_ = now_s;
  for (const auto& id : unpublished_) {
    const auto it = store_.find(id);
    if (it == store_.end() || it->second.received_s) continue;
    it->second.received_s = now_s;
    // kept as long as the controllers hold it
    if (it->second.expiry->first < now_s) {
      expiries_.erase(it->second.expiry);
      it->second.expiry = expiries_.emplace(now_s, id);
    }
  }
  unpublished_.clear();
}

std::span<const CrumbMark> CrumbRelay::LiveCrumbs(double lifetime_s, bool from_drop) {
  // the controllers' rule (GlobalCrumbs): a crumb lives while its expiry is after now
  const double now = published_s_;
  live_marks_.clear();
  for (const auto& id : arrivals_) {
    const Kept& kept = store_.at(id);
    if (!kept.received_s || (!from_drop && *kept.received_s + lifetime_s <= now)) continue;
    for (const auto& c : kept.datagram.crumbs)
      if (!from_drop || c.time_s + lifetime_s > now) live_marks_.push_back({Vec2(c.x_m, c.y_m), c.heading_rad});
  }
  return live_marks_;
}

}  // namespace arena::net
