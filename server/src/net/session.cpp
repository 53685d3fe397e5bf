#include "session.h"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <cstring>

namespace arena::net {

namespace asio = boost::asio;
using protocol::ErrorCode;

Session::Accepted Session::FromTcp(asio::ip::tcp::socket socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  // small sensor lines must not wait for Nagle's algorithm
  boost::system::error_code ignored;
  socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  const std::string address = ec ? "?" : endpoint.address().to_string();
  return {asio::generic::stream_protocol::socket(std::move(socket)), address,
          ec ? "?" : address + ":" + std::to_string(endpoint.port())};
}

Session::Session(asio::ip::tcp::socket socket, SessionHost& host, int id, SessionLimits limits)
    : Session(FromTcp(std::move(socket)), host, id, limits) {}

Session::Session(asio::local::stream_protocol::socket socket, SessionHost& host, int id, SessionLimits limits)
    : Session(Accepted{asio::generic::stream_protocol::socket(std::move(socket)), "unix", "unix:" + std::to_string(id)},
              host, id, limits) {
  unix_ = true;
}

Session::Session(Accepted accepted, SessionHost& host, int id, SessionLimits limits)
    : socket_(std::move(accepted.socket)),
      join_timer_(socket_.get_executor()),
      host_(host),
      id_(id),
      limits_(limits),
      peer_(std::move(accepted.peer)),
      address_(std::move(accepted.address)) {
  tokens_ = limits_.burst_per_robot;
  last_refill_s_ = host_.RateClockSeconds();
}

void Session::Refuse(ErrorCode code, std::string message) { SendError(code, std::move(message), true); }

void Session::Start(std::string greeting) {
  Send(std::move(greeting));
  join_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(limits_.join_timeout_s)));
  join_timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
    if (!ec && !self->joined_ && !self->closed_)
      self->SendError(ErrorCode::kNotJoined, fmt::format("no join within {:g} s", self->limits_.join_timeout_s), true);
  });
  Read();
}

void Session::SetJoined(std::string name, std::vector<int> robots) {
  joined_ = true;
  name_ = std::move(name);
  robots_ = std::move(robots);
  join_timer_.cancel();
  // the token bucket scales with the robots this connection drives
  tokens_ = limits_.burst_per_robot * robots_.size();
}

void Session::Read() {
  socket_.async_read_some(asio::buffer(read_buffer_),
                          [self = shared_from_this()](boost::system::error_code ec, size_t n) {
                            if (self->closed_) return;
                            if (ec) {
                              self->PollLink();  // what the peer wrote before it closed (its bye)
                              self->Close();
                              return;
                            }
                            self->HandleBytes(std::string_view(self->read_buffer_.data(), n));
                            if (!self->closed_ && !self->close_after_write_) self->Read();
                          });
}

bool Session::TakeToken() {
  // a token bucket in simulated time, so fast lockstep runs are not throttled
  const double now = host_.RateClockSeconds();
  const double robots = double(std::max<size_t>(1, robots_.size()));
  tokens_ =
      std::min(limits_.burst_per_robot * robots, tokens_ + (now - last_refill_s_) * limits_.rate_per_robot_hz * robots);
  last_refill_s_ = now;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

void Session::HandleBytes(std::string_view bytes) {
  if (!link_) return HandleLines(bytes);
  // a doorbell: the peer wrote to the region, or made room in it
  PollLink();
  Write();
}

void Session::HandleLines(std::string_view bytes) {
  framer_.Feed(bytes);
  while (auto event = framer_.Pop()) {
    if (closed_ || close_after_write_) return;
    ++stats_.messages_in;
    if (event->kind == protocol::FramerEvent::Kind::kLineTooLong) {
      SendError(ErrorCode::kLineTooLong,
                "line longer than " + std::to_string(protocol::kMaxLineBytes) + " bytes discarded", false);
      continue;
    }
    if (!TakeToken()) {
      // over the rate: dropped, and said once per burst so the error itself cannot flood
      if (stats_.rate_limited++ % 100 == 0)
        SendError(ErrorCode::kRateLimited,
                  "more than " + std::to_string(int(limits_.rate_per_robot_hz)) +
                      " messages per robot per second: message dropped",
                  false);
      continue;
    }
    auto decoded = protocol::DecodeClient(event->line);
    if (!decoded) {
      // a peer that speaks another MAJOR version cannot go on
      SendError(decoded.error().code, decoded.error().message, decoded.error().code == ErrorCode::kVersionMismatch);
      continue;
    }
    host_.OnMessage(*this, std::move(decoded).value());
  }
}

void Session::Send(std::string line, bool droppable, bool write) {
  if (closed_ || close_after_write_) return;
  // a slow reader loses its oldest sensor messages first, never anyone else's time
  if (queue_.size() >= limits_.max_queued_messages * std::max<size_t>(1, robots_.size())) {
    for (auto it = queue_.begin(); it != queue_.end(); ++it)
      if (it->droppable) {
        queued_bytes_ -= it->bytes.size();
        queue_.erase(it);
        ++stats_.sensor_dropped;
        break;
      }
  }
  queued_bytes_ += line.size();
  queue_.push_back({std::move(line), droppable});
  ++stats_.messages_out;
  if (queued_bytes_ + writing_.size() > limits_.max_unsent_bytes) {
    spdlog::warn("session {} ({}): {} bytes unsent, closing", id_, peer_, queued_bytes_ + writing_.size());
    Close();
    return;
  }
  if (write) Write();
}

void Session::SendError(ErrorCode code, std::string message, bool fatal, std::optional<int> robot) {
  ++stats_.errors_sent;
  spdlog::debug("session {} ({}): error {} {}", id_, peer_, protocol::ToString(code), message);
  Send(protocol::Encode(protocol::ServerMessage(protocol::Error{code, std::move(message), robot, fatal})));
  if (fatal) CloseAfterWrite();
}

void Session::Write() {
  if (link_) return WriteToLink();
  if (write_in_flight_ || closed_) return;
  if (queue_.empty()) {
    if (close_after_write_) Close();
    return;
  }
  // everything queued goes out in one write
  writing_.clear();
  for (auto& out : queue_) writing_ += out.bytes;
  queue_.clear();
  queued_bytes_ = 0;
  write_in_flight_ = true;
  asio::async_write(socket_, asio::buffer(writing_), [self = shared_from_this()](boost::system::error_code ec, size_t) {
    self->write_in_flight_ = false;
    self->writing_.clear();
    if (ec) {
      self->Close();
      return;
    }
    self->Write();
  });
}

bool Session::CanShareMemory() const {
  return unix_ && !link_ && !closed_ && !close_after_write_ && !write_in_flight_ && queue_.empty();
}

bool Session::StartSharedMemory(const std::string& welcome) {
  try {
    link_.emplace(protocol::SharedLink::Create());
  } catch (const std::exception& e) {
    spdlog::warn("session {} ({}): no shared memory ({}); the socket carries the lines", id_, peer_, e.what());
    return false;
  }
  // the welcome and the descriptor in one message: the peer gets both with one recvmsg
  iovec iov{const_cast<char*>(welcome.data()), welcome.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof(int));
  const int fd = link_->fd();
  std::memcpy(CMSG_DATA(c), &fd, sizeof fd);
  const ssize_t sent = ::sendmsg(socket_.native_handle(), &msg, MSG_DONTWAIT | MSG_NOSIGNAL);
  link_->ReleaseFd();
  ++stats_.messages_out;
  // nothing else was queued on the socket, so a short write means the peer is gone or stuck
  if (sent != ssize_t(welcome.size())) {
    spdlog::warn("session {} ({}): welcome not written ({}); closing", id_, peer_,
                 sent < 0 ? std::strerror(errno) : "short write");
    Close();
    return true;
  }
  link_->SleepUnlessIncoming();  // the server reads the region when the peer rings, or while polling
  return true;
}

bool Session::PollLink() {
  if (!link_ || closed_) return false;
  bool any = false;
  // at most a ring's worth per call: a peer that writes without pause cannot hold the server here
  for (size_t taken = 0; taken < protocol::SharedLink::kRingBytes;) {
    const size_t n = link_->Read(link_buffer_);
    if (n == 0) break;
    any = true;
    taken += n;
    HandleLines(std::string_view(link_buffer_.data(), n));
    if (closed_) return true;
  }
  if (link_->broken()) {
    CloseBrokenLink();
    return any;
  }
  if (link_->HasIncoming()) PollSoon();
  if (any && link_->TakePeerWaiting()) RingDoorbell();
  return any;
}

void Session::SetPolling(bool polling) {
  if (!link_ || closed_) return;
  if (polling) return link_->Wake();
  if (!link_->SleepUnlessIncoming()) PollSoon();  // bytes came before the mark: read them, then sleep
}

void Session::PollSoon() {
  asio::post(socket_.get_executor(), [self = shared_from_this()] {
    self->PollLink();
    self->SetPolling(false);
  });
}

void Session::WriteToLink() {
  if (closed_) return;
  bool wrote = false;
  while (!queue_.empty()) {
    Outgoing& next = queue_.front();
    const size_t n = link_->Write(next.bytes);
    if (link_->broken()) return CloseBrokenLink();
    wrote |= n > 0;
    queued_bytes_ -= n;
    if (n == next.bytes.size()) {
      queue_.pop_front();
      continue;
    }
    // the rest waits for the peer to make room (it rings then); a line begun is never dropped
    next.bytes.erase(0, n);
    next.droppable = false;
    if (link_->WaitUnlessRoom()) break;
  }
  if (wrote && link_->PeerAsleep()) RingDoorbell();
  if (queue_.empty() && close_after_write_) CloseSoon();
}

void Session::CloseSoon() {
  // as a socket's write completes: after the handler that wrote (the server writes its metrics
  // before the connections it ends close)
  asio::post(socket_.get_executor(), [self = shared_from_this()] { self->Close(); });
}

void Session::CloseBrokenLink() {
  spdlog::warn("session {} ({}): the peer wrote an impossible ring counter; closing", id_, peer_);
  Close();
}

void Session::RingDoorbell() { protocol::SharedLink::RingDoorbell(socket_.native_handle()); }

void Session::CloseAfterWrite() {
  close_after_write_ = true;
  if (link_ && queue_.empty())
    CloseSoon();
  else if (!write_in_flight_ && queue_.empty())
    Close();
}

void Session::Close() {
  if (closed_) return;
  closed_ = true;
  boost::system::error_code ec;
  join_timer_.cancel();
  socket_.shutdown(asio::socket_base::shutdown_both, ec);
  socket_.close(ec);
  host_.OnClosed(*this);
}

}  // namespace arena::net
