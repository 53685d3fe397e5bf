// arena-server end to end: a real server process on port 0, real client sockets.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "arena/client/client.h"
#include "arena/client/crumb_channel.h"
#include "arena_processes.h"

namespace arena::testing {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// a raw line-level peer, for what the client library would never send
class RawPeer {
 public:
  explicit RawPeer(uint16_t port, int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect");
  }
  ~RawPeer() { Close(); }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void Send(const std::string& line) {
    ASSERT_EQ(::send(fd_, line.data(), line.size(), MSG_NOSIGNAL), ssize_t(line.size()));
  }
  // next line as JSON, or null on close or timeout
  json Next(double timeout_s = 5.0) {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      if (auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return json::parse(line);
      }
      const int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count());
      pollfd p{fd_, POLLIN, 0};
      if (left <= 0 || ::poll(&p, 1, left) <= 0) return nullptr;
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return nullptr;
      buffer_.append(chunk, size_t(n));
    }
  }
  // the next message of a type, skipping others
  json NextOf(const std::string& type, double timeout_s = 5.0) {
    for (json m = Next(timeout_s); !m.is_null(); m = Next(timeout_s))
      if (m["type"] == type) return m;
    return nullptr;
  }
  // sends a line and expects a typed error back
  void ExpectError(const std::string& line, const std::string& code, bool fatal = false) {
    Send(line);
    const json e = NextOf("error");
    ASSERT_FALSE(e.is_null()) << "no error for " << line.substr(0, 80);
    EXPECT_EQ(e["code"], code) << line.substr(0, 80) << " -> " << e.dump();
    EXPECT_EQ(e["fatal"], fatal) << e.dump();
  }

 private:
  int fd_ = -1;
  std::string buffer_;
};

// a UDP socket that sends raw datagrams to the crumb channel, as any local process can
class UdpSender {
 public:
  UdpSender(int port, const char* address) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    const int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    inet_pton(AF_INET, address, &to_.sin_addr);
  }
  ~UdpSender() { ::close(fd_); }
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  void Send(const std::string& text) {
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to_), sizeof to_);
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

class ServerTest : public ::testing::Test {
 protected:
  ServerProcess Start(int robots, std::vector<std::string> args, const std::string& sensors = "") {
    const auto world = dir_.Write("world.yaml", sensors.empty() ? RoomWorld(robots) : RoomWorld(robots, sensors));
    args.insert(args.end(), {"--metrics", (dir_.path() / "metrics.json").string()});
    return ServerProcess(world, args, dir_.path() / "server.log");
  }
  json Metrics() { return ReadJson(dir_.path() / "metrics.json"); }
  ScratchDir dir_;
};

TEST_F(ServerTest, HandshakeHelloJoinWelcome) {
  auto server = Start(2, {"--wait-for", "2", "--time-limit", "1"});
  RawPeer peer(server.port());
  const json hello = peer.Next();
  ASSERT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["protocol"], "1.3");
  EXPECT_EQ(hello["robots"], 2);
  EXPECT_EQ(hello["free_robots"], json::array({0, 1}));
  EXPECT_EQ(hello["crumb_port"], server.udp());
  EXPECT_EQ(hello["run"], server.run());
  EXPECT_EQ(hello["mode"], "lockstep");
  peer.Send(R"({"type":"join","protocol":"1.0","name":"raw","robots":[1]})"
            "\n");
  const json welcome = peer.Next();
  ASSERT_EQ(welcome["type"], "welcome");
  EXPECT_EQ(welcome["robots"], json::array({1}));
  EXPECT_TRUE(protocol::IsCrumbKey(welcome["crumb_key"].get<std::string>())) << welcome.dump();
  // the client library does the same, taking the other robot
  client::Client c({"127.0.0.1", server.port(), "lib", {}, 1});
  EXPECT_EQ(c.welcome().robots, std::vector<int>{0});
  EXPECT_EQ(c.hello().free_robots, std::vector<int>{0});
}

// the client library's timeouts (the socket's receive timeout): no message before the run starts
// means nullopt after about the time asked, a wait of 0 returns at once, and a later message
// still arrives on the same connection
TEST_F(ServerTest, TheClientLibraryWaitsAsLongAsItsTimeoutAndNoLonger) {
  auto server = Start(2, {"--time-limit", "1"});
  client::Client a({"127.0.0.1", server.port(), "a", {0}, 1});
  const auto waited = [&](double timeout_s) {
    const auto t0 = Clock::now();
    EXPECT_FALSE(a.NextMessage(timeout_s)) << "nothing is sent before robot 1 has an owner";
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const double first = waited(0.3);
  EXPECT_GE(first, 0.3);
  EXPECT_LT(first, 1.5);
  EXPECT_LT(waited(0.0), 0.05);
  const double again = waited(0.2);  // a shorter wait after a longer one
  EXPECT_GE(again, 0.2);
  EXPECT_LT(again, 1.5);
  std::thread b([&] {
    client::Client c({"127.0.0.1", server.port(), "b", {1}, 1});
    while (auto s = c.NextSensor(5.0)) c.SendDemand(1, s->tick, 0.0, 0.0);
  });
  int64_t ticks = 0;
  while (auto s = a.NextSensor(5.0)) {
    a.SendDemand(0, s->tick, 0.0, 0.0);
    ticks = s->tick + 1;
  }
  b.join();
  ASSERT_EQ(server.Wait(10), 0);
  EXPECT_EQ(ticks, 10) << "every tick reached the client that had timed out before the start";
}

// --listen unix:PATH: the same protocol on a Unix-domain socket, beside TCP; the listening line
// names it, and a client given that line connects through it
TEST_F(ServerTest, AUnixDomainSocketServesBesideTcp) {
  const fs::path socket = dir_.path() / "arena.sock";
  auto server = Start(2, {"--time-limit", "2", "--listen", "unix:" + socket.string()});
  EXPECT_NE(server.listening_line().find(" unix=" + socket.string()), std::string::npos) << server.listening_line();
  const auto address = client::ParseAddress(server.listening_line());
  EXPECT_EQ(address.unix_path, socket.string());
  std::vector<int64_t> ticks(2, 0);
  auto drive = [&](int robot, client::ConnectOptions options) {
    client::Client c(options);
    EXPECT_EQ(c.welcome().robots, std::vector<int>{robot});
    while (auto s = c.NextSensor(5.0)) {
      c.SendDemand(robot, s->tick, 0.5, 0.0);
      ticks[robot] = s->tick;
    }
  };
  client::ConnectOptions over_unix{"", 0, "unix", {0}, 1};
  over_unix.unix_path = address.unix_path;
  std::thread a(drive, 0, over_unix);
  std::thread b(drive, 1, client::ConnectOptions{"127.0.0.1", server.port(), "tcp", {1}, 1});
  a.join();
  b.join();
  ASSERT_EQ(server.Wait(10), 0);
  EXPECT_EQ(Metrics()["ticks"], 20);
  EXPECT_EQ(ticks, (std::vector<int64_t>{19, 19})) << "both transports saw every tick";
  EXPECT_FALSE(fs::exists(socket)) << "the server removes its socket file";
  // a path that does not fit in sun_path is a clear error, on both sides
  const std::string long_path = "unix:" + std::string(200, 'x');
  EXPECT_THROW(client::Client({"", 0, "unix", {}, 1, 1.0, long_path.substr(5)}), client::ClientError);
}

// the shared-memory transport (PROTOCOL.md, section 1): the same run, state hash and all, as
// over the socket, with one connection driving two robots; a TCP connection that asks for it
// keeps the socket
TEST_F(ServerTest, SharedMemoryCarriesTheSameRunAsTheSocket) {
  const fs::path socket = dir_.path() / "arena.sock";
  auto run = [&](bool shared) {
    auto server = Start(4, {"--time-limit", "3", "--listen", "unix:" + socket.string()});
    std::vector<int64_t> last(4, -1);
    auto drive = [&](std::vector<int> robots, bool over_tcp) {
      client::ConnectOptions o{"127.0.0.1", server.port(), "c", robots, 0};
      if (!over_tcp) {
        o.unix_path = socket.string();
        o.shared_memory = shared;
      }
      client::Client c(o);
      EXPECT_EQ(c.shared_memory(), shared && !over_tcp);
      // demands that follow the readings: a reading lost or changed on the way changes the run
      while (auto s = c.NextSensor(5.0)) {
        const auto& sonar = s->sonar_m.value();
        c.SendDemand(s->robot, s->tick, 0.1 * sonar[3], 0.5 * (sonar[1] - sonar[5]));
        EXPECT_EQ(s->tick, last[s->robot] + 1) << "every tick, in order";
        last[s->robot] = s->tick;
      }
      EXPECT_TRUE(c.end().has_value()) << "the end message came through before the close";
    };
    std::thread a(drive, std::vector<int>{0, 1}, false), b(drive, std::vector<int>{2}, false),
        t(drive, std::vector<int>{3}, true);
    a.join();
    b.join();
    t.join();
    EXPECT_EQ(server.Wait(10), 0);
    EXPECT_EQ(last, std::vector<int64_t>(4, 29));
    return Metrics();
  };
  const json over_socket = run(false), over_memory = run(true);
  EXPECT_EQ(over_memory["ticks"], 30);
  EXPECT_EQ(over_memory["state_hash"], over_socket["state_hash"]);
  EXPECT_EQ(over_memory["per_robot"], over_socket["per_robot"]);
  // over TCP the server keeps to the socket: no transport in the welcome
  auto server = Start(1, {"--time-limit", "1"});
  RawPeer tcp(server.port());
  tcp.NextOf("hello");
  tcp.Send(R"({"type":"join","protocol":"1.3","robots":[0],"transport":"shm"})"
           "\n");
  const json welcome = tcp.NextOf("welcome");
  ASSERT_FALSE(welcome.is_null());
  EXPECT_FALSE(welcome.contains("transport")) << welcome.dump();
}

// a controller that writes an impossible counter into its region is closed; the others go on
TEST_F(ServerTest, ASharedMemoryPeerWithImpossibleCountersIsClosedAndHarmsNobody) {
  const fs::path socket = dir_.path() / "arena.sock";
  auto server = Start(2, {"--time-limit", "2", "--listen", "unix:" + socket.string()});
  std::thread good([&] {
    client::ConnectOptions o{"", 0, "good", {1}, 1};
    o.unix_path = socket.string();
    o.shared_memory = true;
    client::Client c(o);
    int64_t last = -1;
    while (auto s = c.NextSensor(5.0)) {
      c.SendDemand(1, s->tick, 0.2, 0.0);
      last = s->tick;
    }
    EXPECT_EQ(last, 19) << "the good controller saw every tick";
  });
  // the bad one speaks the handshake by hand to get at its region
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, socket.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  std::string text;
  char chunk[4096];
  while (text.find('\n') == std::string::npos) {
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    ASSERT_GT(n, 0);
    text.append(chunk, size_t(n));
  }
  const std::string join = R"({"type":"join","protocol":"1.3","robots":[0],"transport":"shm"})"
                           "\n";
  ASSERT_EQ(::send(fd, join.data(), join.size(), 0), ssize_t(join.size()));
  iovec iov{chunk, sizeof chunk};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd, &msg, 0);
  ASSERT_GT(n, 0);
  EXPECT_NE(std::string(chunk, size_t(n)).find(R"("transport":"shm")"), std::string::npos);
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(c->cmsg_type, SCM_RIGHTS);
  int region;
  std::memcpy(&region, CMSG_DATA(c), sizeof region);
  // the up ring's written counter, where PROTOCOL.md puts it: far past what a ring holds
  auto* page = static_cast<uint8_t*>(::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED, region, 0));
  ASSERT_NE(page, MAP_FAILED);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(page), 8), "rnalink1");
  // once the run has started (the first sensor message is in the down ring, written counter at 64)
  const auto* down_written = reinterpret_cast<const std::atomic<uint64_t>*>(page + 64);
  for (const auto until = Clock::now() + std::chrono::seconds(5); down_written->load() == 0;) {
    ASSERT_LT(Clock::now(), until) << "no sensor message";
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const uint64_t impossible = uint64_t(1) << 40;
  std::memcpy(page + 320, &impossible, sizeof impossible);
  ASSERT_EQ(::send(fd, "\n", 1, 0), 1);  // the doorbell
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 5000), 1);
  bool closed = false;
  for (int i = 0; i < 100 && !closed; ++i) {
    const ssize_t r = ::recv(fd, chunk, sizeof chunk, 0);
    closed = r == 0 || (r < 0 && errno == ECONNRESET);
  }
  EXPECT_TRUE(closed) << "the server closes the connection";
  good.join();
  ASSERT_EQ(server.Wait(10), 0) << (std::stringstream() << std::ifstream(dir_.path() / "server.log").rdbuf()).str();
  EXPECT_EQ(Metrics()["per_robot"][0]["broken_reason"], "disconnect");
  ::munmap(page, 4096);
  ::close(region);
  ::close(fd);
}

// a lockstep tick whose lines do not fit in the region (300 robots with the laser on one
// connection, about 1.4 MB): the server writes what fits, the controller rings when it has made
// room, and every line arrives whole
TEST_F(ServerTest, ALockstepTickLargerThanTheRegionArrivesWhole) {
  std::string rows = "    " + std::string(52, '#') + "\n";
  for (int y = 0; y < 40; ++y) rows += "    #" + std::string(50, '.') + "#\n";
  rows += "    " + std::string(52, '#') + "\n";
  std::string poses;
  std::vector<int> ids;
  for (int i = 0; i < 300; ++i) {
    poses += (i ? ", [" : "[") + std::to_string(2.0 + 2.5 * (i % 20)) + ", " + std::to_string(2.0 + 2.5 * (i / 20)) +
             ", 0.5]";
    ids.push_back(i);
  }
  const auto world = dir_.Write("big.yaml", "map:\n  ascii: |\n" + rows +
                                                "  resolution_m: 1.0\nzones:\n  - {name: home, min_m: [1, 1], max_m: "
                                                "[4, 41]}\n  - {name: goal, min_m: [38, 1], max_m: [41, 41]}\n"
                                                "robots:\n  poses: [" +
                                                poses + "]\n  sensors: [position, compass, odometry, sonar, laser]\n");
  const fs::path socket = dir_.path() / "arena.sock";
  ServerProcess server(world,
                       {"--time-limit", "1", "--deadline", "20", "--listen", "unix:" + socket.string(), "--metrics",
                        (dir_.path() / "metrics.json").string()},
                       dir_.path() / "server.log");
  client::ConnectOptions o{"", 0, "packed", ids, 0};
  o.unix_path = socket.string();
  o.shared_memory = true;
  client::Client c(o);
  ASSERT_TRUE(c.shared_memory());
  std::vector<int> messages(11, 0), lasers(11, 0);
  while (auto s = c.NextSensor(30.0)) {
    ++messages.at(size_t(s->tick));
    if (s->laser_m) ++lasers.at(size_t(s->tick));
    c.SendDemand(s->robot, s->tick, 0.1, 0.0);
  }
  ASSERT_EQ(server.Wait(10), 0);
  std::vector<int> expected(10, 300);
  expected.push_back(0);
  EXPECT_EQ(messages, expected) << "every robot's message of every tick";
  EXPECT_EQ(lasers[0] + lasers[1], 300) << "the laser's ticks carry 300 scans";
  EXPECT_EQ(ReadJson(dir_.path() / "metrics.json")["per_robot"][0]["broken"], false) << "no deadline missed";
}

// a controller that stops reading while the server writes faster than the region holds: the server
// queues and drops stale sensor messages as on a socket, and what the controller reads afterwards is
// whole lines of ever later ticks
TEST_F(ServerTest, ASharedMemoryReaderThatFallsBehindGetsWholeLinesAfterwards) {
  const fs::path socket = dir_.path() / "arena.sock";
  auto server =
      Start(10, {"--mode", "realtime", "--speedup", "10", "--time-limit", "60", "--listen", "unix:" + socket.string()},
            "[position, compass, odometry, sonar, laser, regions, landmarks]");
  client::ConnectOptions o{"", 0, "slow", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, 0};
  o.unix_path = socket.string();
  o.shared_memory = true;
  client::Client c(o);
  ASSERT_TRUE(c.shared_memory());
  auto first = c.NextSensor(5.0);
  ASSERT_TRUE(first);
  // 2 s at 10x: 200 ticks of 10 laser messages, some 5 MB, beyond the 1 MiB ring
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::vector<int64_t> last(10, -1);
  int64_t newest = 0;
  int got = 0;
  const auto start = Clock::now();
  while (Clock::now() - start < std::chrono::seconds(1)) {
    auto s = c.NextSensor(1.0);  // a torn line would throw here
    ASSERT_TRUE(s);
    EXPECT_GT(s->tick, last[s->robot]) << "each robot's ticks only go forward";
    last[s->robot] = s->tick;
    newest = std::max(newest, s->tick);
    ++got;
  }
  EXPECT_GT(newest, first->tick + 200) << "the controller caught up with the run";
  EXPECT_GT(got, 1000);
  server.process().Signal(SIGTERM);
  ASSERT_EQ(server.Wait(10), 0);
  EXPECT_GT(Metrics()["sessions"]["sensor_dropped"].get<int>(), 0) << "stale sensor messages went, as on a socket";
}

TEST_F(ServerTest, EveryBadInputGetsItsTypedErrorAndHarmsNobody) {
  auto server = Start(2, {"--wait-for", "2", "--time-limit", "1"});
  RawPeer a(server.port());
  a.NextOf("hello");
  a.ExpectError("this is not json\n", "malformed_json");
  a.ExpectError(R"({"type":"dance"})"
                "\n",
                "unknown_type");
  a.ExpectError(R"({"type":"demand","robot":0,"tick":0})"
                "\n",
                "missing_field");
  a.ExpectError(R"({"type":"join","protocol":"1.0","count":"two"})"
                "\n",
                "bad_field");
  a.ExpectError(R"({"type":"demand","robot":0,"tick":0,"speed_mps":1,"turn_rate_radps":0})"
                "\n",
                "not_joined");
  a.ExpectError(std::string(70000, 'x') + "\n", "line_too_long");
  a.ExpectError(R"({"type":"join","protocol":"1.0","robots":[5]})"
                "\n",
                "no_such_robot");
  a.Send(R"({"type":"join","protocol":"1.0","robots":[0]})"
         "\n");
  ASSERT_EQ(a.NextOf("welcome")["robots"], json::array({0}));
  a.ExpectError(R"({"type":"join","protocol":"1.0","robots":[1]})"
                "\n",
                "already_joined");
  a.ExpectError(R"({"type":"demand","robot":1,"tick":0,"speed_mps":1,"turn_rate_radps":0})"
                "\n",
                "not_owner");
  a.ExpectError(R"({"type":"demand","robot":0,"tick":0,"speed_mps":1e400,"turn_rate_radps":0})"
                "\n",
                "bad_field");
  a.ExpectError(R"({"type":"demand","robot":0,"tick":0,"speed_mps":"fast","turn_rate_radps":0})"
                "\n",
                "bad_field");
  // someone else's robot
  RawPeer b(server.port());
  b.NextOf("hello");
  b.ExpectError(R"({"type":"join","protocol":"1.0","robots":[0]})"
                "\n",
                "robot_taken");
  // another MAJOR version: fatal, the connection closes
  RawPeer c(server.port());
  c.NextOf("hello");
  c.ExpectError(R"({"type":"join","protocol":"2.0","count":1})"
                "\n",
                "version_mismatch", true);
  EXPECT_TRUE(c.Next(2.0).is_null()) << "closed after a fatal error";
  // an abrupt disconnect in the middle of a line
  {
    RawPeer d(server.port());
    d.NextOf("hello");
    d.Send(R"({"type":"join","proto)");
  }
  // a flood: over the rate limit messages are dropped with rate_limited, nothing else happens
  std::string flood;
  for (int i = 0; i < 3000; ++i)
    flood += R"({"type":"report","robot":0,"values":{"x":1}})"
             "\n";
  a.Send(flood);
  EXPECT_EQ(a.NextOf("error")["code"], "rate_limited");
  // the server is fine: b takes the free robot, the run starts and ends normally
  b.Send(R"({"type":"join","protocol":"1.0","robots":[1]})"
         "\n");
  EXPECT_EQ(b.NextOf("welcome")["robots"], json::array({1}));
  const json s = b.NextOf("sensor");
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["robot"], 1);
  EXPECT_EQ(s["tick"], 0);
  EXPECT_EQ(server.process().Poll(), std::nullopt) << "still running";
}

TEST_F(ServerTest, ConnectionCapRefusesWithServerFull) {
  auto server = Start(1, {"--max-connections", "1", "--time-limit", "1"});
  RawPeer first(server.port());
  ASSERT_EQ(first.Next()["type"], "hello");
  RawPeer second(server.port());
  const json e = second.Next();
  ASSERT_EQ(e["type"], "error") << "no hello: the refusal comes instead";
  EXPECT_EQ(e["code"], "server_full");
  EXPECT_TRUE(second.Next(2.0).is_null());
}

TEST_F(ServerTest, RealtimeSendsTenMessagesPerSecondAndDemandsMoveTheRobot) {
  auto server = Start(1, {"--mode", "realtime", "--time-limit", "3.5"});
  client::Client c({"127.0.0.1", server.port(), "rt", {}, 1});
  ASSERT_FALSE(c.lockstep());
  auto first = c.NextSensor(2.0);
  ASSERT_TRUE(first);
  const double x0 = (*first->position_m)[0];
  // one demand, sent once: the robot keeps it
  c.SendDemand(0, first->tick, 1.0, 0.0);
  const auto start = Clock::now();
  int messages = 0;
  std::optional<protocol::Sensor> last;
  while (auto s = c.NextSensor(2.0)) {
    ++messages;
    last = s;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_NEAR(messages / wall, 10.0, 1.0) << messages << " messages in " << wall << " s";
  ASSERT_TRUE(last);
  EXPECT_NEAR((*last->position_m)[0] - x0, 1.0 * last->time_s, 0.3) << "1 m/s along +x";
  EXPECT_NEAR(*last->speed_mps, 1.0, 0.05);
  ASSERT_TRUE(c.end());
  EXPECT_EQ(c.end()->reason, "time_limit");
  server.Wait(5);
  const json m = Metrics();
  EXPECT_EQ(m["mode"], "realtime");
  ASSERT_TRUE(m.contains("tick_lateness_ms"));
  EXPECT_LT(m["tick_lateness_ms"]["p99"].get<double>(), 50.0);
}

TEST_F(ServerTest, LockstepBrokenControllersStopAndTheRunGoesOn) {
  auto server = Start(3, {"--time-limit", "4", "--deadline", "0.5"});
  std::atomic<int> good_ticks{0};
  std::thread good([&] {
    client::Client c({"127.0.0.1", server.port(), "good", {0}, 1});
    while (auto s = c.NextSensor(5.0)) {
      c.SendDemand(0, s->tick, 0.5, 0.1);
      ++good_ticks;
    }
  });
  std::thread vanishing([&] {
    client::Client c({"127.0.0.1", server.port(), "vanishing", {1}, 1});
    while (auto s = c.NextSensor(5.0)) {
      if (s->tick == 20) return;  // disconnects abruptly (the destructor closes the socket)
      c.SendDemand(1, s->tick, 0.5, 0.0);
    }
  });
  std::thread silent([&] {
    client::Client c({"127.0.0.1", server.port(), "silent", {2}, 1});
    while (auto s = c.NextSensor(5.0)) {
      if (s->tick >= 10) continue;  // stays connected but stops answering
      c.SendDemand(2, s->tick, 0.5, 0.0);
    }
  });
  good.join();
  vanishing.join();
  silent.join();
  ASSERT_EQ(server.Wait(10), 0);
  const json m = Metrics();
  EXPECT_EQ(m["end_reason"], "time_limit");
  EXPECT_EQ(m["ticks"], 40);
  EXPECT_EQ(good_ticks.load(), 40) << "the good controller saw every tick";
  EXPECT_EQ(m["broken_robots"], 2);
  EXPECT_FALSE(m["per_robot"][0]["broken"]);
  EXPECT_EQ(m["per_robot"][1]["broken_reason"], "disconnect");
  EXPECT_EQ(m["per_robot"][1]["broken_tick"], 20);
  EXPECT_EQ(m["per_robot"][2]["broken_reason"], "deadline");
  EXPECT_EQ(m["per_robot"][2]["broken_tick"], 10);
}

TEST_F(ServerTest, LockstepByeIsToldApartFromAVanishedController) {
  auto server = Start(2, {"--time-limit", "3", "--deadline", "0.5"});
  std::thread leaving([&] {
    client::Client c({"127.0.0.1", server.port(), "leaving", {0}, 1});
    while (auto s = c.NextSensor(5.0)) {
      if (s->tick == 15) return c.Bye();
      c.SendDemand(0, s->tick, 0.5, 0.0);
    }
  });
  std::thread vanishing([&] {
    client::Client c({"127.0.0.1", server.port(), "vanishing", {1}, 1});
    while (auto s = c.NextSensor(5.0)) {
      if (s->tick == 20) return;  // the destructor closes the socket without a bye
      c.SendDemand(1, s->tick, 0.5, 0.0);
    }
  });
  leaving.join();
  vanishing.join();
  ASSERT_EQ(server.Wait(10), 0);
  const json m = Metrics();
  EXPECT_EQ(m["per_robot"][0]["broken_reason"], "bye");
  EXPECT_EQ(m["per_robot"][0]["broken_tick"], 15);
  EXPECT_EQ(m["per_robot"][1]["broken_reason"], "disconnect");
  EXPECT_EQ(m["per_robot"][1]["broken_tick"], 20);
}

TEST_F(ServerTest, AClientThatStopsReadingLosesOnlyItsOwnStaleMessages) {
  // 8 laser-carrying robots on a connection that never reads, 1 on one that does, at 10x
  auto server = Start(9, {"--mode", "realtime", "--speedup", "10", "--time-limit", "60"},
                      "[position, compass, odometry, sonar, laser, regions, landmarks]");
  RawPeer lazy(server.port(), 4096);
  lazy.NextOf("hello");
  lazy.Send(R"({"type":"join","protocol":"1.0","robots":[0,1,2,3,4,5,6,7]})"
            "\n");
  ASSERT_FALSE(lazy.NextOf("welcome").is_null());
  client::Client reader({"127.0.0.1", server.port(), "reader", {8}, 1});
  const auto start = Clock::now();
  int got = 0;
  while (Clock::now() - start < std::chrono::seconds(3))
    if (reader.NextSensor(1.0)) ++got;
  EXPECT_GT(got, int(0.9 * 3 * 100)) << "the reader keeps its 100 messages per second";
  server.process().Signal(SIGTERM);
  ASSERT_EQ(server.Wait(10), 0);
  const json m = Metrics();
  EXPECT_EQ(m["end_reason"], "sigterm") << "a signal still writes the metrics";
  EXPECT_GT(m["sessions"]["sensor_dropped"].get<int>(), 0) << "the lazy reader's oldest sensor messages went";
}

TEST_F(ServerTest, CrumbsCrossTheUdpChannelAndLockstepAnnouncesThem) {
  auto server = Start(2, {"--time-limit", "2"});
  std::thread other([&] {
    client::Client c({"127.0.0.1", server.port(), "listener", {1}, 1});
    client::CrumbChannel channel(uint16_t(c.hello().crumb_port), c.hello().crumb_address, c.hello().run,
                                 c.welcome().crumb_key);
    client::CrumbInbox inbox(channel, c);
    size_t received = 0;
    while (auto s = c.NextSensor(5.0)) {
      for (const auto& d : inbox.Collect(*s)) received += d.crumbs.size();
      c.SendDemand(1, s->tick, 0, 0);
    }
    EXPECT_EQ(received, 300u) << "every announced crumb, exactly once";
  });
  client::Client c({"127.0.0.1", server.port(), "sender", {0}, 1});
  client::CrumbChannel channel(uint16_t(c.hello().crumb_port), c.hello().crumb_address, c.hello().run,
                               c.welcome().crumb_key);
  client::CrumbInbox inbox(channel, c);
  std::vector<protocol::Crumb> crumbs;
  for (int i = 0; i < 300; ++i) crumbs.push_back({i * 0.1, 1.0, 0.5, i * 0.1});
  size_t own = 0;
  while (auto s = c.NextSensor(5.0)) {
    for (const auto& d : inbox.Collect(*s)) own += d.crumbs.size();
    std::vector<protocol::CrumbDatagram> sent;
    if (s->tick == 3) {
      sent = channel.Broadcast(0, crumbs);
      EXPECT_GT(sent.size(), 1u) << "300 crumbs need several datagrams";
    }
    if (s->tick == 4) {
      ASSERT_TRUE(s->crumbs_due);
      EXPECT_EQ(s->crumbs_due->size(), channel.stats().datagrams_sent) << "announced a tick later";
    }
    c.SendDemand(0, s->tick, 0, 0, sent);
  }
  other.join();
  EXPECT_EQ(own, 300u) << "the sender hears its own crumbs too";
  server.Wait(5);
  const json m = Metrics();
  EXPECT_GT(m["crumb_channel"]["datagrams_heard"].get<int>(), 0) << "the server heard them on UDP";
  EXPECT_EQ(m["crumb_channel"]["crumbs"], 300);
}

TEST_F(ServerTest, InboxPrefersTheOwnersCopyAndCapsWhatItHolds) {
  // another key holder broadcasts its version of robot 0's next datagram first: robot 1's inbox holds
  // two copies, cannot tell the owner's, and fetches the server's; never-announced ones stay capped
  auto server = Start(2, {"--wait-for", "2", "--time-limit", "1"});
  client::Client a({"127.0.0.1", server.port(), "owner", {0}, 1});
  client::Client b({"127.0.0.1", server.port(), "listener", {1}, 1});
  auto channel = [](const client::Client& c) {
    return std::make_unique<client::CrumbChannel>(uint16_t(c.hello().crumb_port), c.hello().crumb_address,
                                                  c.hello().run, c.welcome().crumb_key);
  };
  auto ch_a = channel(a), ch_b = channel(b), ch_c = channel(b);
  client::CrumbInbox inbox(*ch_b, b), small(*ch_c, b, 3);
  const auto s0a = a.NextSensor(5.0);
  const auto s0b = b.NextSensor(5.0);
  ASSERT_TRUE(s0a && s0b);
  {
    UdpSender udp(server.udp(), "127.255.255.255");  // every socket on the port gets a broadcast
    auto send = [&](const protocol::CrumbDatagram& d) {
      udp.Send(protocol::SignDatagram(protocol::EncodeDatagram(d), b.welcome().crumb_key));
    };
    send({server.run(), 0, 0, 0, 1, {{9.0, 9.0, 0.0, 0.0}}});
    for (uint32_t seq = 0; seq < 5; ++seq) send({server.run(), 5, seq, 0, 1, {{1.0, 1.0, 0.0, 0.0}}});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(inbox.Collect(*s0b).empty());
  EXPECT_TRUE(small.Collect(*s0b).empty());
  EXPECT_EQ(ch_c->stats().held_dropped, 3u);
  const auto real = ch_a->Broadcast(0, {{2.0, 3.0, 0.5, 0.0}});
  a.SendDemand(0, s0a->tick, 0, 0, real);
  b.SendDemand(1, s0b->tick, 0, 0);
  const auto s1b = b.NextSensor(5.0);
  ASSERT_TRUE(s1b && s1b->crumbs_due);
  EXPECT_EQ(*s1b->crumbs_due, (std::vector<protocol::DatagramId>{{0, 0}}));
  EXPECT_EQ(inbox.Collect(*s1b), real);
  EXPECT_EQ(ch_b->stats().disputed, 1u);
  EXPECT_EQ(ch_b->stats().fetched, 1u);
}

TEST_F(ServerTest, MalformedAndForeignDatagramsAreDroppedAndCounted) {
  auto server = Start(1, {"--time-limit", "1"});
  client::Client c({"127.0.0.1", server.port(), "c", {}, 1});
  const std::string key = c.welcome().crumb_key;
  const std::string foreign =
      R"({"type":"crumbs","v":1,"run":"someone-else","sender":0,"seq":0,"part":0,"parts":1,"crumbs":[]})";
  {
    UdpSender udp(server.udp(), "127.255.255.255");
    udp.Send(protocol::SignDatagram("{garbage}", key));
    udp.Send(protocol::SignDatagram(std::string(5000, '{') + "}", key));
    udp.Send(protocol::SignDatagram(foreign, key));
    udp.Send(foreign);                                                // unsigned
    udp.Send(protocol::SignDatagram(foreign, std::string(64, '0')));  // signed with another key
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  while (auto s = c.NextSensor(5.0)) c.SendDemand(0, s->tick, 0, 0);
  server.Wait(5);
  const json m = Metrics();
  EXPECT_EQ(m["crumb_channel"]["malformed_dropped"], 2);
  EXPECT_EQ(m["crumb_channel"]["foreign_run_dropped"], 1);
  EXPECT_EQ(m["crumb_channel"]["unauthenticated_dropped"], 2);
}

TEST_F(ServerTest, FetchRepliesFitInALineAndClientsAskAgainForTheRest) {
  // three robots announce 30 full datagrams each in one tick; a fourth controller hears no UDP
  // at all and must fetch all 90, more than one 64 KB reply holds
  auto server = Start(4, {"--time-limit", "1"});
  std::vector<std::thread> senders;
  for (int robot = 0; robot < 3; ++robot)
    senders.emplace_back([&, robot] {
      client::Client c({"127.0.0.1", server.port(), "sender", {robot}, 1});
      client::CrumbChannel channel(uint16_t(c.hello().crumb_port), c.hello().crumb_address, c.hello().run,
                                   c.welcome().crumb_key);
      client::CrumbInbox inbox(channel, c);
      std::vector<protocol::Crumb> crumbs;
      for (int i = 0; i < 600; ++i) crumbs.push_back({robot + i * 0.0123456789, 1.0 / (i + 1), 0.5, i * 0.1});
      while (auto s = c.NextSensor(5.0)) {
        inbox.Collect(*s);
        std::vector<protocol::CrumbDatagram> sent;
        if (s->tick == 3) sent = channel.Broadcast(robot, crumbs);
        c.SendDemand(robot, s->tick, 0, 0, sent);
      }
    });
  client::Client deaf({"127.0.0.1", server.port(), "deaf", {3}, 1});
  client::CrumbChannel elsewhere(0, "127.255.255.255", deaf.hello().run,
                                 deaf.welcome().crumb_key);  // another port: hears nothing
  client::CrumbInbox inbox(elsewhere, deaf);
  size_t datagrams = 0;
  while (auto s = deaf.NextSensor(5.0)) {
    if (s->tick == 4) {
      ASSERT_TRUE(s->crumbs_due);
      EXPECT_GT(s->crumbs_due->size(), 60u);
    }
    datagrams += inbox.Collect(*s).size();
    deaf.SendDemand(3, s->tick, 0, 0);
  }
  for (auto& t : senders) t.join();
  EXPECT_GT(datagrams, 60u);
  EXPECT_EQ(elsewhere.stats().fetched, datagrams) << "every one fetched over TCP";
  server.Wait(5);
  EXPECT_GT(Metrics()["crumb_channel"]["fetches"].get<int>(), 1) << "more than one reply was needed";
}

TEST_F(ServerTest, ReportNamesPerRobotAreCappedAndMetricsAreReplacedWhole) {
  // a reader holding the old metrics file keeps it whole: the new one is renamed over it
  const auto metrics = dir_.path() / "metrics.json";
  { std::ofstream(metrics) << "{\"old\": true}\n"; }
  std::filesystem::create_hard_link(metrics, dir_.path() / "held.json");
  auto server = Start(1, {"--wait-for", "1", "--deadline", "30"});
  RawPeer peer(server.port());
  peer.NextOf("hello");
  peer.Send(R"({"type":"join","protocol":"1.0","robots":[0]})"
            "\n");
  ASSERT_FALSE(peer.NextOf("welcome").is_null());
  std::string report = R"({"type":"report","robot":0,"values":{)";
  for (int i = 0; i < 70; ++i)
    report += std::string(i ? "," : "") + "\"name" + std::string(i < 10 ? "0" : "") + std::to_string(i) +
              "\":" + std::to_string(i);
  report += "}}\n";
  peer.ExpectError(report, "bad_field");
  // known names still update; new ones are refused again
  peer.ExpectError(R"({"type":"report","robot":0,"values":{"name00":7,"extra":1}})"
                   "\n",
                   "bad_field");
  peer.Close();
  ASSERT_EQ(server.Wait(10), 0);
  const json r = Metrics()["per_robot"][0];
  EXPECT_EQ(r["report"].size(), 64u);
  EXPECT_EQ(r["report"]["name00"], 7.0);
  EXPECT_FALSE(r["report"].contains("name64"));
  EXPECT_EQ(r["report_names_dropped"], 7);
  EXPECT_EQ(ReadJson(dir_.path() / "held.json"), json({{"old", true}}));
  for (const auto& entry : std::filesystem::directory_iterator(dir_.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

// user + system CPU seconds of a process
double CpuSeconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), {});
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string f;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i)
    if (i >= 14) ticks += std::stod(f);
  return ticks / double(::sysconf(_SC_CLK_TCK));
}

TEST_F(ServerTest, OutOfDescriptorsTheAcceptLoopWaitsAndRecovers) {
  auto server = Start(1, {"--wait-for", "1", "--time-limit", "1", "--log-level", "info"});
  const pid_t pid = server.process().pid();
  const auto log_text = [&] {
    std::ifstream log(dir_.path() / "server.log");
    return std::string((std::istreambuf_iterator<char>(log)), {});
  };
  const std::string warning = "retrying every 100 ms";
  const auto open_fds = std::distance(std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd"),
                                      std::filesystem::directory_iterator());
  // room for about two more descriptors (the count can include one the server is about to close)
  const std::string limit = std::to_string(open_fds + 2);
  ASSERT_EQ(std::system(("prlimit --pid " + std::to_string(pid) + " --nofile=" + limit + ":" + limit).c_str()), 0);
  // connect until one is not served: the server has logged EMFILE and that connection waits in the backlog
  std::vector<std::unique_ptr<RawPeer>> held;
  std::unique_ptr<RawPeer> waiting;
  while (!waiting && held.size() < 8) {
    auto peer = std::make_unique<RawPeer>(server.port());
    json hello;
    for (int i = 0; i < 100 && hello.is_null(); ++i) {
      const bool warned = log_text().find(warning) != std::string::npos;
      hello = peer->NextOf("hello", 0.1);
      if (warned && hello.is_null()) break;
    }
    (hello.is_null() ? waiting : held.emplace_back()) = std::move(peer);
  }
  ASSERT_TRUE(waiting) << "no EMFILE with the descriptor limit at " << limit;
  ASSERT_FALSE(held.empty());
  const double cpu0 = CpuSeconds(pid);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_LT(CpuSeconds(pid) - cpu0, 0.5) << "the accept loop spins on EMFILE";
  const std::string text = log_text();  // some 30 retries so far
  EXPECT_EQ(text.find(warning), text.rfind(warning)) << "logged once:\n" << text;
  held.clear();  // descriptors come free: the waiting connection is served
  ASSERT_FALSE(waiting->NextOf("hello", 5.0).is_null());
  // logged before the hello was sent
  EXPECT_NE(log_text().find("descriptors available again"), std::string::npos) << log_text();
}

TEST_F(ServerTest, UnjoinedConnectionsCannotLockNewcomersOut) {
  auto server = Start(1, {"--max-connections", "4", "--wait-for", "1", "--time-limit", "1"});
  // a holder fills every place and never joins
  std::vector<std::unique_ptr<RawPeer>> holder;
  for (int i = 0; i < 4; ++i) {
    holder.push_back(std::make_unique<RawPeer>(server.port()));
    ASSERT_EQ(holder.back()->Next()["type"], "hello");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  // a newcomer still gets in and joins; the holder's oldest connection made room
  client::Client c({"127.0.0.1", server.port(), "newcomer", {0}, 1});
  EXPECT_EQ(c.welcome().robots, std::vector<int>{0});
  const json e = holder[0]->NextOf("error");
  ASSERT_FALSE(e.is_null());
  EXPECT_EQ(e["code"], "not_joined");
  EXPECT_EQ(e["fatal"], true);
  EXPECT_TRUE(holder[0]->Next(2.0).is_null());
}

TEST_F(ServerTest, StoredDatagramsExpireWithTheirCrumbs) {
  auto server = Start(
      1, {"--mode", "realtime", "--wait-for", "0", "--speedup", "4", "--time-limit", "3", "--crumb-lifetime", "1"});
  client::Client joined({"127.0.0.1", server.port(), "key", {}, 1});
  {
    UdpSender udp(server.udp(), "127.0.0.1");
    for (uint32_t seq = 0; seq < 20; ++seq) {
      udp.Send(protocol::SignDatagram(protocol::EncodeDatagram({server.run(), 0, seq, 0, 1, {{1.0, 2.0, 0.0, 0.0}}}),
                                      joined.welcome().crumb_key));
    }
  }
  ASSERT_EQ(server.Wait(10), 0);
  const json c = Metrics()["crumb_channel"];
  EXPECT_EQ(c["datagrams_heard"], 20);
  EXPECT_EQ(c["datagrams_expired"], 20) << c.dump();
  EXPECT_EQ(c["datagrams_stored"], 0);
}

}  // namespace
}  // namespace arena::testing
