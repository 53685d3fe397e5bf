#include "arena/client/client.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <regex>

namespace arena::client {

using protocol::ErrorCode;

constexpr const char* kBrokenLink = "shared memory: the server wrote an impossible ring counter";

ServerAddress ParseAddress(const std::string& text) {
  static const std::regex kTcp(R"(tcp=([^ :]+):(\d+))"), kPlain(R"(^([^ :]+):(\d+)$)");
  static const std::regex kUnixField(R"((?:^| )unix=(\S+))"), kUnix(R"(^unix:(.+)$)"), kShm(R"(^shm:(.+)$)");
  std::smatch m;
  if (std::regex_match(text, m, kShm)) return {"", 0, m[1].str(), true};
  if (std::regex_search(text, m, kUnixField) || std::regex_match(text, m, kUnix)) return {"", 0, m[1].str()};
  if (std::regex_search(text, m, kTcp) || std::regex_match(text, m, kPlain))
    return {m[1].str(), uint16_t(std::stoi(m[2].str()))};
  throw ClientError(std::nullopt, "not a server address (HOST:PORT): '" + text + "'");
}

namespace {

int ConnectTcp(const std::string& host, uint16_t port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (int rc = getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); rc != 0)
    throw ClientError(std::nullopt, "cannot resolve " + host + ": " + gai_strerror(rc));
  std::string last_error = "no address";
  int connected = -1;
  for (addrinfo* a = found; a && connected < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      connected = fd;
    } else {
      last_error = std::strerror(errno);
      ::close(fd);
    }
  }
  freeaddrinfo(found);
  if (connected < 0)
    throw ClientError(std::nullopt, "cannot connect to " + host + ":" + std::to_string(port) + ": " + last_error);
  const int one = 1;
  setsockopt(connected, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return connected;
}

int ConnectUnix(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path)
    throw ClientError(std::nullopt, "unix socket path longer than " + std::to_string(sizeof addr.sun_path - 1) +
                                        " bytes: '" + path + "'");
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ClientError(std::nullopt, std::string("unix socket: ") + std::strerror(errno));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw ClientError(std::nullopt, "cannot connect to unix:" + path + ": " + why);
  }
  return fd;
}

}  // namespace

Client::Client(const ConnectOptions& options) {
  if (!options.unix_path.empty())
    fd_ = ConnectUnix(options.unix_path);
  else
    fd_ = ConnectTcp(options.host, options.port);

  // the handshake: hello, join, welcome
  auto first = ReadMessage(options.timeout_s);
  if (!first) throw ClientError(std::nullopt, "no hello from the server");
  if (auto* e = std::get_if<protocol::Error>(&*first)) throw ClientError(e->code, "server refused: " + e->message);
  if (!std::holds_alternative<protocol::Hello>(*first))
    throw ClientError(std::nullopt, "server did not start with hello");
  hello_ = std::get<protocol::Hello>(*first);
  protocol::Join join;
  join.name = options.name;
  if (options.shared_memory && !options.unix_path.empty()) join.transport = "shm";
  if (options.robots.empty())
    join.count = options.count;
  else
    join.robots = options.robots;
  SendRaw(protocol::Encode(protocol::ClientMessage(join)));
  while (true) {
    auto reply = ReadMessage(options.timeout_s);
    if (!reply) throw ClientError(std::nullopt, "no welcome from the server");
    if (auto* w = std::get_if<protocol::Welcome>(&*reply)) {
      welcome_ = *w;
      if (welcome_.transport == "shm") AttachLink();
      break;
    }
    if (auto* e = std::get_if<protocol::Error>(&*reply)) throw ClientError(e->code, "join refused: " + e->message);
    backlog_.push_back(std::move(*reply));
  }
}

Client::~Client() {
  if (received_fd_ >= 0) ::close(received_fd_);
  if (fd_ >= 0) {
    try {
      Flush();
    } catch (const ClientError&) {
    }
    ::close(fd_);
  }
}

void Client::SendRaw(const std::string& line) {
  Queue(line);
  Flush();
}

void Client::Queue(const std::string& line) { unsent_ += line; }

void Client::Flush() {
  if (link_) return FlushToLink();
  size_t sent = 0;
  while (sent < unsent_.size()) {
    const ssize_t n = ::send(fd_, unsent_.data() + sent, unsent_.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      unsent_.clear();
      throw ClientError(std::nullopt, std::string("send: ") + std::strerror(errno));
    }
    sent += size_t(n);
  }
  unsent_.clear();
}

void Client::FlushUnlessMoreToRead() {
  if (backlog_.empty() && framer_.pending() == 0) Flush();
}

std::optional<protocol::ServerMessage> Client::ReadMessage(double timeout_s) {
  const auto deadline =
      timeout_s < 0
          ? Clock::time_point::max()
          : Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  char buffer[65536];
  while (true) {
    while (auto event = framer_.Pop()) {
      if (event->kind == protocol::FramerEvent::Kind::kLineTooLong)
        throw ClientError(ErrorCode::kLineTooLong, "the server sent an over-long line");
      auto decoded = protocol::DecodeServer(event->line);
      if (!decoded && decoded.error().code == ErrorCode::kUnknownType) {
        ++unknown_messages_;  // a newer MINOR version may add message types: skip them
        continue;
      }
      if (!decoded) throw ClientError(decoded.error().code, "bad message from the server: " + decoded.error().message);
      return std::move(decoded).value();
    }
    if (link_ && ReadLink(buffer, sizeof buffer)) continue;  // the region outlives a closed socket
    if (fd_ < 0) return std::nullopt;
    if (!unsent_.empty()) Flush();  // never wait for the server with an answer unsent
    if (link_ && lockstep() && SpinForLink(deadline)) continue;
    if (link_ && !link_->SleepUnlessIncoming()) continue;
    int wait_ms = -1;
    if (timeout_s >= 0) {
      // rounded up to whole milliseconds: poll must not give up before the deadline
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
      wait_ms = left < 0 ? 0 : int((left + 999) / 1000);
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = wait_ms == 0 ? 0 : ::poll(&p, 1, wait_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      if (link_) link_->Wake();
      return std::nullopt;
    }
    const ssize_t n = ReceiveFromSocket(buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd_);
      fd_ = -1;
      continue;  // hand out what is already framed (or in the region), then report the close
    }
    if (link_)
      link_->Wake();  // doorbells: the region has news
    else
      framer_.Feed(std::string_view(buffer, size_t(n)));
  }
}

// recvmsg, to take a descriptor the server attaches (the shared-memory region with the welcome)
ssize_t Client::ReceiveFromSocket(char* buffer, size_t size) {
  iovec iov{buffer, size};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int) * 4)];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_CMSG_CLOEXEC);
  if (n < 0) return n;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_RIGHTS) continue;
    const size_t count = (c->cmsg_len - CMSG_LEN(0)) / sizeof(int);
    for (size_t i = 0; i < count; ++i) {
      int fd;
      std::memcpy(&fd, CMSG_DATA(c) + i * sizeof(int), sizeof fd);
      if (received_fd_ >= 0) ::close(received_fd_);  // only the newest counts
      received_fd_ = fd;
    }
  }
  return n;
}

void Client::AttachLink() {
  if (received_fd_ < 0) throw ClientError(std::nullopt, "the welcome grants shared memory but carries no region");
  try {
    link_.emplace(protocol::SharedLink::Attach(received_fd_));
  } catch (const std::runtime_error& e) {
    throw ClientError(std::nullopt, std::string("shared memory: ") + e.what());
  }
  received_fd_ = -1;  // the link owns it
  link_->ReleaseFd();
  // from here on the socket carries doorbells only: what followed the welcome in its buffer is one
  framer_.Reset();
}

bool Client::ReadLink(char* buffer, size_t size) {
  const size_t n = link_->Read({buffer, size});
  if (link_->broken()) throw ClientError(std::nullopt, kBrokenLink);
  if (n == 0) return false;
  framer_.Feed(std::string_view(buffer, n));
  if (link_->TakePeerWaiting()) RingDoorbell();
  return true;
}

// In lockstep the next message comes as soon as the slowest controller has answered, typically
// within a fraction of a millisecond: polling the region (one load) and yielding the core between
// polls costs less than sleeping on the socket and being woken (bench/README.md, "The
// shared-memory transport"). True when something arrived.
bool Client::SpinForLink(Clock::time_point deadline) const {
  const auto until =
      std::min(deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(protocol::SharedLink::kSpinSeconds)));
  do {
    if (link_->HasIncoming()) return true;
    sched_yield();
  } while (Clock::now() < until);
  return link_->HasIncoming();
}

void Client::FlushToLink() {
  size_t sent = 0;
  while (sent < unsent_.size()) {
    const size_t n = link_->Write(std::string_view(unsent_).substr(sent));
    if (link_->broken()) {
      unsent_.clear();
      throw ClientError(std::nullopt, kBrokenLink);
    }
    sent += n;
    if (n > 0 && link_->PeerAsleep()) RingDoorbell();
    if (sent < unsent_.size() && link_->WaitUnlessRoom()) WaitForDoorbell();
  }
  unsent_.clear();
}

void Client::WaitForDoorbell() {
  char bells[256];
  while (fd_ >= 0) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, -1) < 0 && errno != EINTR) break;
    const ssize_t n = ::recv(fd_, bells, sizeof bells, MSG_DONTWAIT);
    if (n > 0) return;
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    break;
  }
  unsent_.clear();
  throw ClientError(std::nullopt, "send: the server closed the connection");
}

void Client::RingDoorbell() { protocol::SharedLink::RingDoorbell(fd_); }

std::optional<protocol::ServerMessage> Client::NextMessage(double timeout_s) {
  if (!backlog_.empty()) {
    auto m = std::move(backlog_.front());
    backlog_.pop_front();
    return m;
  }
  return ReadMessage(timeout_s);
}

std::optional<protocol::Sensor> Client::NextSensor(double timeout_s) {
  while (true) {
    auto message = NextMessage(timeout_s);
    if (!message) return std::nullopt;
    if (auto* s = std::get_if<protocol::Sensor>(&*message)) return std::move(*s);
    if (auto* e = std::get_if<protocol::Error>(&*message)) {
      if (e->fatal) throw ClientError(e->code, "server: " + e->message);
      errors_.push_back(*e);
      continue;
    }
    if (auto* end = std::get_if<protocol::End>(&*message)) {
      end_ = *end;
      return std::nullopt;
    }
  }
}

void Client::SendDemand(int robot, int64_t tick, double speed_mps, double turn_rate_radps,
                        const std::vector<protocol::CrumbDatagram>& crumbs) {
  protocol::Demand d{robot, tick, speed_mps, turn_rate_radps, std::nullopt};
  if (lockstep() && !crumbs.empty()) d.crumbs = crumbs;
  out_.clear();
  protocol::EncodeTo(protocol::ClientMessage(std::move(d)), out_);
  Queue(out_);
  FlushUnlessMoreToRead();
}

void Client::SendReport(int robot, const std::map<std::string, double>& values) {
  // written with the robot's demand, which follows it
  Queue(protocol::Encode(protocol::ClientMessage(protocol::Report{robot, values})));
}

std::vector<protocol::CrumbDatagram> Client::Fetch(const std::vector<protocol::DatagramId>& ids, double timeout_s) {
  SendRaw(protocol::Encode(protocol::ClientMessage(protocol::Fetch{ids})));
  std::deque<protocol::ServerMessage> kept;
  std::vector<protocol::CrumbDatagram> result;
  while (true) {
    auto m = ReadMessage(timeout_s);
    if (!m) break;
    if (auto* d = std::get_if<protocol::Datagrams>(&*m)) {
      result = std::move(d->items);
      break;
    }
    kept.push_back(std::move(*m));
  }
  // messages that overtook the answer stay in order for NextSensor
  for (auto it = kept.rbegin(); it != kept.rend(); ++it) backlog_.push_front(std::move(*it));
  return result;
}

void Client::Bye() {
  if (fd_ < 0) return;
  try {
    SendRaw(protocol::Encode(protocol::ClientMessage(protocol::Bye{})));
  } catch (const ClientError&) {
  }
  ::shutdown(fd_, SHUT_WR);
}

}  // namespace arena::client
