#include "crumb_relay.h"

#include <algorithm>

#include "arena/protocol/codec.h"

namespace arena::net {

CrumbRelay::CrumbRelay(std::string run_id) : run_id_(std::move(run_id)) {}

void CrumbRelay::Hear(std::string_view payload) {
  auto decoded = protocol::DecodeDatagram(payload);
  if (!decoded) {
    ++stats_.malformed;
  } else if (decoded.value().run != run_id_) {
    ++stats_.foreign;
  } else {
    ++stats_.datagrams_heard;
    Store(std::move(decoded).value());
  }
}

void CrumbRelay::Announce(int robot, std::vector<protocol::CrumbDatagram> copies) {
  for (auto& datagram : copies) {
    // each id is announced once, and an id means one datagram: the first version kept
    const auto id = protocol::IdOf(datagram);
    const auto stored = store_.find(id);
    if (datagram.run != run_id_ || datagram.sender != robot || announced_.count(id) ||
        (stored != store_.end() && !(stored->second == datagram))) {
      ++stats_.rejected_copies;
      continue;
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
      bytes += protocol::EncodeDatagram(it->second).size() + 1;
      if (bytes > protocol::kMaxLineBytes) break;
      reply.items.push_back(it->second);
    }
  ++stats_.fetches;
  return reply;
}

void CrumbRelay::Store(protocol::CrumbDatagram datagram) {
  const auto id = protocol::IdOf(datagram);
  if (store_.count(id)) return;
  stats_.crumbs += datagram.crumbs.size();
  for (const auto& c : datagram.crumbs) drawn_.push_back({{Vec2(c.x_m, c.y_m), c.heading_rad}, c.time_s});
  store_.emplace(id, std::move(datagram));
}

std::span<const CrumbMark> CrumbRelay::LiveCrumbs(double now_s, double lifetime_s) {
  // crumbs evaporate after their lifetime (paper, section 4)
  const double oldest = now_s - lifetime_s;
  while (!drawn_.empty() && drawn_.front().time_s < oldest) drawn_.pop_front();
  live_marks_.clear();
  for (const auto& d : drawn_)
    if (d.time_s >= oldest) live_marks_.push_back(d.mark);
  return live_marks_;
}

}  // namespace arena::net
