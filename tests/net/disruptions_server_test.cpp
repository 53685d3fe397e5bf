// Failures, map events and the radio model through a real arena-server process and real sockets.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <thread>

#include "arena/client/client.h"
#include "arena/client/crumb_channel.h"
#include "arena_processes.h"

namespace arena::testing {
namespace {

using nlohmann::json;

TEST(DisruptionsServer, AFailedRobotRefusesDemandsWithItsTypedErrorAndIsAnObstacle) {
  ScratchDir dir;
  // robots at (2, 2) and (3.5, 2) facing +x; robot 1 fails at 0.5 s and is repaired 2 s later
  const auto world = dir.Write("world.yaml", RoomWorld(2));
  ServerProcess server(world,
                       {"--time-limit", "4", "--metrics", (dir.path() / "metrics.json").string(), "--failures",
                        "{schedule: [{time_s: 0.5, robots: [1]}], repair_after_s: 2.0}"},
                       dir.path() / "server.log");
  client::Client c({"127.0.0.1", server.port(), "test", {0, 1}, 0});
  std::map<int64_t, protocol::Sensor> seen[2];
  while (auto s = c.NextSensor(5.0)) {
    seen[s->robot][s->tick] = *s;
    // robot 1 always asks to drive on; robot 0 drives into it once it has failed
    const double speed = s->robot == 1 ? 0.5 : (s->tick >= 5 ? 1.5 : 0.0);
    c.SendDemand(s->robot, s->tick, speed, 0.0);
  }
  ASSERT_EQ(server.Wait(10), 0);
  ASSERT_EQ(seen[1].size(), 40u);
  for (const auto& [tick, s] : seen[1]) EXPECT_EQ(s.failed, tick >= 5 && tick < 25) << "tick " << tick;
  for (const auto& [tick, s] : seen[0]) EXPECT_FALSE(s.failed);
  // every demand of a failed tick refused with robot_failed, naming the robot, and no other error
  int refused = 0;
  for (const auto& e : c.errors()) {
    EXPECT_EQ(e.code, protocol::ErrorCode::kRobotFailed) << e.message;
    EXPECT_EQ(e.robot, 1);
    EXPECT_FALSE(e.fatal);
    ++refused;
  }
  EXPECT_EQ(refused, 20);
  // it stood still, pushed or not, and robot 0's sonar saw it and its body stopped at it
  const auto held = *seen[1][5].position_m;
  for (int64_t t = 5; t <= 25; ++t) EXPECT_EQ(*seen[1][t].position_m, held) << "tick " << t;
  EXPECT_GT((*seen[1][39].position_m)[0], held[0] + 0.3) << "repaired, it drives again";
  EXPECT_NEAR(seen[0][5].sonar_m->at(3), held[0] - 0.3 - 2.0, 1e-3);
  EXPECT_TRUE(seen[0][20].stalled);
  EXPECT_EQ(seen[0][20].sonar_m->at(3), 0.5) << "in contact: the sonar's minimum";
  EXPECT_NEAR((*seen[0][24].position_m)[0], held[0] - 0.6, 0.05);
  const json m = ReadJson(dir.path() / "metrics.json");
  EXPECT_EQ(m["disruptions"]["failures"], 1);
  EXPECT_EQ(m["disruptions"]["repairs"], 1);
  EXPECT_EQ(m["broken_robots"], 0) << "a failed robot is not broken: its controller answered every tick";
}

TEST(DisruptionsServer, TheRadioModelsLossRangeAndLatencyPerReceiver) {
  ScratchDir dir;
  // robots at (2, 2), (3.5, 2) and (5, 2): robot 1 is 1.5 m from robot 0, robot 2 is 3 m away
  const auto world = dir.Write("world.yaml", RoomWorld(3));
  const double loss = 0.3;
  ServerProcess server(world,
                       {"--time-limit", "60", "--metrics", (dir.path() / "metrics.json").string(), "--radio",
                        "{loss: 0.3, range_m: 2.0, latency_ticks: 3}"},
                       dir.path() / "server.log");
  client::Client c({"127.0.0.1", server.port(), "test", {0, 1, 2}, 0});
  std::map<protocol::DatagramId, int64_t> heard[3];  // per receiver: id -> the tick it was due
  while (auto s = c.NextSensor(5.0)) {
    for (const auto& id : *s->crumbs_due) EXPECT_TRUE(heard[s->robot].emplace(id, s->tick).second) << "once";
    std::vector<protocol::CrumbDatagram> copies;
    // robot 0 announces one datagram per tick, seq = tick (only the attached copy matters in lockstep)
    if (s->robot == 0) copies.push_back({server.run(), 0, uint32_t(s->tick), 0, 1, {{2.0, 2.0, 0.0, s->time_s}}});
    c.SendDemand(s->robot, s->tick, 0.0, 0.0, copies);
  }
  ASSERT_EQ(server.Wait(10), 0);
  // the sender gets its own at once (tick + 1); robot 1 three ticks later unless lost; robot 2 never
  EXPECT_EQ(heard[0].size(), 599u);
  for (const auto& [id, tick] : heard[0]) EXPECT_EQ(tick, int64_t(id.seq) + 1);
  for (const auto& [id, tick] : heard[1]) EXPECT_EQ(tick, int64_t(id.seq) + 4);
  EXPECT_TRUE(heard[2].empty()) << "out of range";
  // robot 1 got n - lost of the n datagrams whose delivery falls within the run: binomial(n, 1 - loss)
  const int n = 596;  // seq 0..595 are due by tick 599, the last one published
  const double k = double(heard[1].size()), mean = n * (1 - loss), sd = std::sqrt(n * loss * (1 - loss));
  EXPECT_NEAR(k, mean, 4.5 * sd) << "delivered " << k << " of " << n;
  const json m = ReadJson(dir.path() / "metrics.json");
  EXPECT_EQ(m["radio"]["out_of_range"], m["radio"]["offered"].get<int>() / 2);
  EXPECT_EQ(m["radio"]["lost"].get<int>() + m["radio"]["delivered"].get<int>(), m["radio"]["out_of_range"]);
}

TEST(DisruptionsServer, InRealtimeEachConnectionGetsItsOwnPortAndTheServerRelaysByTheModel) {
  ScratchDir dir;
  const auto world = dir.Write("world.yaml", RoomWorld(3));
  ServerProcess server(world, {"--mode", "realtime", "--time-limit", "60", "--radio", "{loss: 0.3, range_m: 2.0}"},
                       dir.path() / "server.log");
  std::vector<std::unique_ptr<client::Client>> links;
  std::vector<std::unique_ptr<client::CrumbChannel>> channels;
  std::set<int> ports;
  for (int i = 0; i < 3; ++i) {
    links.push_back(std::make_unique<client::Client>(client::ConnectOptions{"127.0.0.1", server.port(), "t", {i}, 0}));
    const auto& hello = links.back()->hello();
    ports.insert(hello.crumb_port);
    channels.push_back(std::make_unique<client::CrumbChannel>(uint16_t(hello.crumb_port), hello.crumb_address,
                                                              hello.run, links.back()->welcome().crumb_key));
  }
  EXPECT_EQ(ports.size(), 3u) << "a port per connection";
  // robot 0 broadcasts 300 one-crumb datagrams; robot 1 is 1.5 m away, robot 2 3 m
  const int n = 300;
  // read while sending: a socket's receive buffer holds only a few hundred datagrams
  size_t got[3] = {0, 0, 0};
  auto drain = [&] {
    bool any = false;
    for (int i = 0; i < 3; ++i) {
      const size_t k = channels[i]->Drain().size();
      got[i] += k;
      any = any || k > 0;
    }
    return any;
  };
  for (int k = 0; k < n; ++k) {
    channels[0]->Broadcast(0, {{2.0, 2.0, 0.0, 0.1 * k}});
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    drain();
  }
  for (int quiet = 0; quiet < 5;) {  // until half a second passes without a datagram
    channels[1]->Wait(0.1);
    quiet = drain() ? 0 : quiet + 1;
  }
  EXPECT_EQ(got[0], size_t(n)) << "the sender hears itself on its own port";
  EXPECT_EQ(got[2], 0u) << "out of range";
  const double mean = n * 0.7, sd = std::sqrt(n * 0.3 * 0.7);
  EXPECT_NEAR(double(got[1]), mean, 4.5 * sd);
}

}  // namespace
}  // namespace arena::testing
