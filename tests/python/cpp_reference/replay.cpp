// Replays recorded controller inputs through the C++ controllers, for the Python twin's tests (tests/python).
// stdin: JSON lines {"robot": id, "sensor": "<sensor line>", "received": ["<datagram>", ...]}.
// stdout: one line per input, "speed turn announce_count" with the doubles as %a hex floats.
// Usage: replay TYPE SEED. Built by CMake as arena-test-replay (tests/CMakeLists.txt).
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "arena/protocol/codec.h"
#include "arena/protocol/crumbs.h"
#include "controller.h"

int main(int argc, char** argv) {
  using namespace arena;
  if (argc < 3) {
    std::fprintf(stderr, "usage: replay TYPE SEED < trace.jsonl\n");
    return 2;
  }
  const auto kind = controllers::ParseKind(argv[1]);
  const uint64_t seed = std::stoull(argv[2]);
  controllers::ControllerParams params;
  std::map<int, std::unique_ptr<controllers::Controller>> brains;
  std::string line;
  while (std::getline(std::cin, line)) {
    const auto j = nlohmann::json::parse(line);
    const int robot = j["robot"].get<int>();
    auto& brain = brains[robot];
    if (!brain) brain = std::make_unique<controllers::Controller>(kind, params, seed * 1000003ull + uint64_t(robot));
    auto decoded = protocol::DecodeServer(j["sensor"].get<std::string>());
    if (!decoded) {
      std::fprintf(stderr, "bad sensor line: %s\n", decoded.error().message.c_str());
      return 1;
    }
    const auto& sensor = std::get<protocol::Sensor>(decoded.value());
    std::vector<protocol::CrumbDatagram> received;
    for (const auto& d : j["received"]) received.push_back(protocol::DecodeDatagram(d.get<std::string>()).value());
    const auto out = brain->Step(sensor, received);
    std::printf("%a %a %zu\n", out.command.speed_mps, out.command.turn_rate_radps, out.announce.size());
  }
  for (const auto& [robot, brain] : brains) {
    std::printf("report %d", robot);
    for (const auto& [k, v] : brain->Report()) std::printf(" %s=%a", k.c_str(), v);
    std::printf("\n");
  }
  return 0;
}
