#include "arena/client/crumb_channel.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace arena::client {

CrumbChannel::CrumbChannel(uint16_t port, const std::string& broadcast_address, std::string run, std::string crumb_key)
    : port_(port), address_(broadcast_address), run_(std::move(run)), crumb_key_(std::move(crumb_key)) {
  if (!protocol::IsCrumbKey(crumb_key_))
    throw ClientError(std::nullopt, "crumb channel: the crumb key is not 64 hex digits (a server older than 1.1?)");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw ClientError(std::nullopt, std::string("crumb channel socket: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw ClientError(std::nullopt, "crumb channel: cannot bind UDP port " + std::to_string(port) + ": " + why);
  }
}

CrumbChannel::~CrumbChannel() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<protocol::CrumbDatagram> CrumbChannel::Broadcast(int sender, const std::vector<protocol::Crumb>& crumbs) {
  uint32_t& next_seq = next_seq_[sender];
  auto datagrams = protocol::ChunkCrumbs(run_, sender, next_seq, crumbs, protocol::kMaxUnsignedDatagramBytes);
  next_seq += uint32_t(datagrams.size());
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port_);
  inet_pton(AF_INET, address_.c_str(), &to.sin_addr);
  for (const auto& d : datagrams) {
    const std::string text = protocol::SignDatagram(protocol::EncodeDatagram(d), crumb_key_);
    // a lost datagram is no error: lockstep runs fetch it, realtime runs live with it
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    ++stats_.datagrams_sent;
    stats_.crumbs_sent += d.crumbs.size();
  }
  return datagrams;
}

std::vector<protocol::CrumbDatagram> CrumbChannel::Drain() {
  std::vector<protocol::CrumbDatagram> out;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) break;  // EAGAIN: nothing more for now
    const auto signed_text = protocol::VerifyDatagram(std::string_view(buffer, size_t(n)), crumb_key_);
    if (!signed_text) {
      ++stats_.unauthenticated;
      continue;
    }
    auto decoded = protocol::DecodeDatagram(*signed_text);
    if (!decoded) {
      ++stats_.malformed;
    } else if (decoded.value().run != run_) {
      ++stats_.foreign;
    } else {
      ++stats_.datagrams_received;
      stats_.crumbs_received += decoded.value().crumbs.size();
      out.push_back(std::move(decoded).value());
    }
  }
  return out;
}

bool CrumbChannel::Wait(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, int(timeout_s * 1000)) > 0;
}

void CrumbInbox::Absorb() {
  for (auto& d : channel_.Drain()) {
    const auto id = protocol::IdOf(d);
    if (applied_.count(id)) continue;
    if (const auto it = held_.find(id); it != held_.end()) {
      // two versions of one id: only the owner's copy, which the server holds, may win
      if (!(it->second == d) && disputed_.insert(id).second) ++channel_.stats().disputed;
      continue;
    }
    if (held_.size() >= max_held_) {
      disputed_.erase(held_.begin()->first);
      held_.erase(held_.begin());
      ++channel_.stats().held_dropped;
    }
    held_.emplace(id, std::move(d));
  }
}

std::vector<protocol::CrumbDatagram> CrumbInbox::Collect(const protocol::Sensor& sensor) {
  if (sensor.tick == last_tick_) return last_;
  last_tick_ = sensor.tick;
  last_.clear();
  Absorb();
  if (!client_.lockstep()) {
    // realtime: apply on arrival
    for (auto& [id, d] : held_) last_.push_back(std::move(d));
    held_.clear();
    disputed_.clear();
    return last_;
  }
  // lockstep: exactly the announced datagrams, in the announced order, each once
  std::vector<protocol::DatagramId> due;
  if (sensor.crumbs_due)
    for (const auto& id : *sensor.crumbs_due)
      if (applied_.insert(id).second) due.push_back(id);
  auto missing = [&] {
    std::vector<protocol::DatagramId> ids;
    for (const auto& id : due)
      if (!held_.count(id) || disputed_.count(id)) ids.push_back(id);
    return ids;
  };
  // loopback UDP is fast: wait a little for stragglers before asking the server
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
  while (!missing().empty() && std::chrono::steady_clock::now() < give_up) {
    channel_.Wait(0.005);
    Absorb();
  }
  // a reply holds what fits in one line: ask again while it brings something
  for (auto lost = missing(); !lost.empty(); lost = missing()) {
    auto got = client_.Fetch(lost);
    if (got.empty()) throw ClientError(std::nullopt, "crumb datagrams announced but neither received nor fetchable");
    for (auto& d : got) {
      ++channel_.stats().fetched;
      ++channel_.stats().datagrams_received;
      channel_.stats().crumbs_received += d.crumbs.size();
      disputed_.erase(protocol::IdOf(d));
      held_.insert_or_assign(protocol::IdOf(d), std::move(d));
    }
  }
  for (const auto& id : due) {
    auto it = held_.find(id);
    last_.push_back(std::move(it->second));
    held_.erase(it);
  }
  // datagrams that can no longer be announced (already applied) are not kept
  for (auto it = held_.begin(); it != held_.end();) it = applied_.count(it->first) ? held_.erase(it) : std::next(it);
  for (auto it = disputed_.begin(); it != disputed_.end();) it = held_.count(*it) ? std::next(it) : disputed_.erase(it);
  return last_;
}

}  // namespace arena::client
