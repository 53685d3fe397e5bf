// The per-tick messages through arena::protocol's codec and through the JSON libraries directly:
// nlohmann-json (its writer, its plain parser) and simdjson (DOM parser, fields read without a
// nlohmann tree). Figures and the command: bench/README.md, "JSON codec".
#include <benchmark/benchmark.h>
#include <simdjson.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "arena/protocol/codec.h"
#include "arena/protocol/crumbs.h"
#include "codec_internal.h"
#include "json.h"

namespace arena::protocol {
namespace {

using Json = nlohmann::json;

// the messages

Sensor MakeSensor(bool laser) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> range(0.0, 8.0);
  Sensor s;
  s.robot = 3;
  s.tick = 1526;
  s.time_s = 152.6;
  s.position_m = std::array<double, 2>{7.312456789, 4.05123};
  s.heading_rad = 0.7054321;
  s.speed_mps = 0.4;
  s.turn_rate_radps = -0.8;
  s.sonar_m = std::array<double, kSonarBeams>{5, 5, 5, 2.3123456, 5, 5, 0.75};
  if (laser) {
    std::array<double, kLaserBeams> scan{};
    for (double& r : scan) r = range(rng);
    s.laser_m = scan;
  }
  s.regions = std::array<bool, kRegionCount>{true, false, false, true, false, false, false, false};
  s.home_bearing_rad = -2.0;
  s.goal_bearing_rad = 0.785;
  s.deliveries = 2;
  s.crumbs_due = std::vector<DatagramId>{{1, 7}, {1, 8}, {4, 0}};
  return s;
}

Demand MakeDemand(bool crumbs) {
  Demand d;
  d.robot = 3;
  d.tick = 1525;
  d.speed_mps = 0.4;
  d.turn_rate_radps = -0.8;
  if (crumbs) {
    // one announcement of 60 crumbs rounded as PROTOCOL.md advises: two full datagrams
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> xy(0.0, 33.0);
    std::uniform_real_distribution<double> angle(-3.14, 3.14);
    std::vector<Crumb> trail;
    for (int i = 0; i < 60; ++i) {
      trail.push_back(Crumb{std::round(xy(rng) * 1e3) / 1e3, std::round(xy(rng) * 1e3) / 1e3,
                            std::round(angle(rng) * 1e4) / 1e4, 0.5 * i});
    }
    d.crumbs = ChunkCrumbs("20240513-101500-4f2a", 3, 17, trail);
  }
  return d;
}

const std::string& DemandLine(bool crumbs) {
  static const std::string plain = Encode(ClientMessage{MakeDemand(false)});
  static const std::string with = Encode(ClientMessage{MakeDemand(true)});
  return crumbs ? with : plain;
}

const std::string& SensorLine(bool laser) {
  static const std::string plain = Encode(ServerMessage{MakeSensor(false)});
  static const std::string with = Encode(ServerMessage{MakeSensor(true)});
  return laser ? with : plain;
}

void Label(benchmark::State& state, const std::string& line) {
  state.SetLabel(std::to_string(line.size()) + " bytes");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * line.size()));
}

// decoding with the codec: DecodeClient takes the demand fast path; the general path parses into a
// nlohmann tree and reads the fields with per-field errors

void CodecDecodeDemand(benchmark::State& state) {
  const std::string& line = DemandLine(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeClient(line));
  Label(state, line);
}

void CodecDecodeDemandTree(benchmark::State& state) {
  const std::string& line = DemandLine(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(detail::DecodeClientGeneralForTest(line));
  Label(state, line);
}

void CodecDecodeSensor(benchmark::State& state) {
  const std::string& line = SensorLine(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeServer(line));
  Label(state, line);
}

void CodecDecodeSensorTree(benchmark::State& state) {
  const std::string& line = SensorLine(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(detail::DecodeServerGeneralForTest(line));
  Label(state, line);
}

// the parse step alone, text to tree

void ParseTreeCodec(benchmark::State& state) {
  const std::string& line = state.range(0) != 0 ? SensorLine(true) : DemandLine(true);
  for (auto _ : state) {
    Json tree;
    benchmark::DoNotOptimize(detail::ParseJson(line, tree));
  }
  Label(state, line);
}

void ParseTreeNlohmannPlain(benchmark::State& state) {
  const std::string& line = state.range(0) != 0 ? SensorLine(true) : DemandLine(true);
  for (auto _ : state) benchmark::DoNotOptimize(Json::parse(line, nullptr, false));
  Label(state, line);
}

// simdjson: the DOM parser (it validates the whole line), reused as a connection would reuse it

simdjson::dom::parser& Simd() {
  static simdjson::dom::parser parser = [] {
    simdjson::dom::parser p;
    if (p.allocate(kMaxLineBytes, detail::kMaxDepth) != simdjson::SUCCESS) std::abort();
    return p;
  }();
  return parser;
}

bool SimdDouble(simdjson::dom::element e, double& out) { return e.get_double().get(out) == simdjson::SUCCESS; }

bool SimdDatagram(simdjson::dom::element e, CrumbDatagram& d) {
  simdjson::dom::object o;
  std::string_view type;
  std::string_view run;
  std::int64_t v = 0, sender = 0, seq = 0, part = 0, parts = 0;
  simdjson::dom::array crumbs;
  if (e.get_object().get(o) || o["type"].get_string().get(type) || type != "crumbs" || o["v"].get_int64().get(v) ||
      o["run"].get_string().get(run) || o["sender"].get_int64().get(sender) || o["seq"].get_int64().get(seq) ||
      o["part"].get_int64().get(part) || o["parts"].get_int64().get(parts) || o["crumbs"].get_array().get(crumbs)) {
    return false;
  }
  d.run = std::string(run);
  d.sender = static_cast<int>(sender);
  d.seq = static_cast<std::uint32_t>(seq);
  d.part = static_cast<int>(part);
  d.parts = static_cast<int>(parts);
  d.crumbs.clear();
  for (simdjson::dom::element c : crumbs) {
    simdjson::dom::array q;
    if (c.get_array().get(q) || q.size() != 4) return false;
    Crumb crumb;
    if (!SimdDouble(q.at(0), crumb.x_m) || !SimdDouble(q.at(1), crumb.y_m) || !SimdDouble(q.at(2), crumb.heading_rad) ||
        !SimdDouble(q.at(3), crumb.time_s)) {
      return false;
    }
    d.crumbs.push_back(crumb);
  }
  return true;
}

bool SimdDemand(std::string_view line, Demand& d) {
  simdjson::dom::object o;
  if (Simd().parse(line.data(), line.size()).get(o)) return false;
  std::int64_t robot = 0;
  if (o["robot"].get_int64().get(robot) || o["tick"].get_int64().get(d.tick) ||
      o["speed_mps"].get_double().get(d.speed_mps) || o["turn_rate_radps"].get_double().get(d.turn_rate_radps)) {
    return false;
  }
  d.robot = static_cast<int>(robot);
  simdjson::dom::array crumbs;
  if (o["crumbs"].get_array().get(crumbs) == simdjson::SUCCESS) {
    d.crumbs.emplace();
    for (simdjson::dom::element e : crumbs) {
      if (!SimdDatagram(e, d.crumbs->emplace_back())) return false;
    }
  }
  return true;
}

template <std::size_t N>
bool SimdDoubles(simdjson::dom::object o, std::string_view key, std::optional<std::array<double, N>>& out) {
  simdjson::dom::array a;
  if (o[key].get_array().get(a)) return true;  // absent: fine
  if (a.size() != N) return false;
  out.emplace();
  std::size_t i = 0;
  for (simdjson::dom::element e : a) {
    if (!SimdDouble(e, (*out)[i++])) return false;
  }
  return true;
}

bool SimdSensor(std::string_view line, Sensor& s) {
  simdjson::dom::object o;
  if (Simd().parse(line.data(), line.size()).get(o)) return false;
  std::int64_t robot = 0, deliveries = 0;
  if (o["robot"].get_int64().get(robot) || o["tick"].get_int64().get(s.tick) ||
      o["time_s"].get_double().get(s.time_s) || o["loaded"].get_bool().get(s.loaded) ||
      o["stalled"].get_bool().get(s.stalled) || o["deliveries"].get_int64().get(deliveries)) {
    return false;
  }
  s.robot = static_cast<int>(robot);
  s.deliveries = static_cast<int>(deliveries);
  for (auto [key, field] :
       {std::pair{"heading_rad", &s.heading_rad}, std::pair{"speed_mps", &s.speed_mps},
        std::pair{"turn_rate_radps", &s.turn_rate_radps}, std::pair{"home_bearing_rad", &s.home_bearing_rad},
        std::pair{"goal_bearing_rad", &s.goal_bearing_rad}}) {
    double v = 0;
    if (o[key].get_double().get(v) == simdjson::SUCCESS) *field = v;
  }
  if (!SimdDoubles(o, "position_m", s.position_m) || !SimdDoubles(o, "sonar_m", s.sonar_m) ||
      !SimdDoubles(o, "laser_m", s.laser_m)) {
    return false;
  }
  simdjson::dom::array regions;
  if (o["regions"].get_array().get(regions) == simdjson::SUCCESS) {
    if (regions.size() != kRegionCount) return false;
    s.regions.emplace();
    std::size_t i = 0;
    for (simdjson::dom::element e : regions) {
      if (e.get_bool().get((*s.regions)[i++])) return false;
    }
  }
  simdjson::dom::array due;
  if (o["crumbs_due"].get_array().get(due) == simdjson::SUCCESS) {
    s.crumbs_due.emplace();
    for (simdjson::dom::element e : due) {
      simdjson::dom::array pair;
      std::int64_t sender = 0, seq = 0;
      if (e.get_array().get(pair) || pair.size() != 2 || pair.at(0).get_int64().get(sender) ||
          pair.at(1).get_int64().get(seq)) {
        return false;
      }
      s.crumbs_due->push_back(DatagramId{static_cast<int>(sender), static_cast<std::uint32_t>(seq)});
    }
  }
  return true;
}

void SimdjsonDecodeDemand(benchmark::State& state) {
  const std::string& line = DemandLine(state.range(0) != 0);
  Demand check;
  if (!SimdDemand(line, check) || check != MakeDemand(state.range(0) != 0)) state.SkipWithError("simdjson misread");
  for (auto _ : state) {
    Demand d;
    benchmark::DoNotOptimize(SimdDemand(line, d));
    benchmark::DoNotOptimize(d);
  }
  Label(state, line);
}

void SimdjsonDecodeSensor(benchmark::State& state) {
  const std::string& line = SensorLine(state.range(0) != 0);
  Sensor check;
  if (!SimdSensor(line, check) || check != MakeSensor(state.range(0) != 0)) state.SkipWithError("simdjson misread");
  for (auto _ : state) {
    Sensor s;
    benchmark::DoNotOptimize(SimdSensor(line, s));
    benchmark::DoNotOptimize(s);
  }
  Label(state, line);
}

// encoding a sensor: the codec's writer against nlohmann's (build the tree, dump it); simdjson 3.0 has no writer

void CodecEncodeSensor(benchmark::State& state) {
  const Sensor sensor = MakeSensor(state.range(0) != 0);
  std::string out;
  for (auto _ : state) {
    out.clear();
    EncodeSensor(sensor, out);
    benchmark::DoNotOptimize(out.data());
  }
  Label(state, out);
}

Json SensorTree(const Sensor& m) {
  Json j = Json::object();
  j["type"] = "sensor";
  j["robot"] = m.robot;
  j["tick"] = m.tick;
  j["time_s"] = m.time_s;
  if (m.position_m) j["position_m"] = *m.position_m;
  if (m.heading_rad) j["heading_rad"] = *m.heading_rad;
  if (m.speed_mps) j["speed_mps"] = *m.speed_mps;
  if (m.turn_rate_radps) j["turn_rate_radps"] = *m.turn_rate_radps;
  if (m.sonar_m) j["sonar_m"] = *m.sonar_m;
  if (m.laser_m) j["laser_m"] = *m.laser_m;
  if (m.regions) j["regions"] = *m.regions;
  if (m.home_bearing_rad) j["home_bearing_rad"] = *m.home_bearing_rad;
  if (m.goal_bearing_rad) j["goal_bearing_rad"] = *m.goal_bearing_rad;
  j["loaded"] = m.loaded;
  j["stalled"] = m.stalled;
  j["deliveries"] = m.deliveries;
  if (m.crumbs_due) {
    Json due = Json::array();
    for (const DatagramId& id : *m.crumbs_due) due.push_back({id.sender, id.seq});
    j["crumbs_due"] = std::move(due);
  }
  return j;
}

void NlohmannEncodeSensor(benchmark::State& state) {
  const Sensor sensor = MakeSensor(state.range(0) != 0);
  std::string out;
  for (auto _ : state) {
    out = SensorTree(sensor).dump();
    out += '\n';
    benchmark::DoNotOptimize(out.data());
  }
  if (!DecodeServer(out).ok() || std::get<Sensor>(DecodeServer(out).value()) != sensor) {
    state.SkipWithError("nlohmann's line does not decode to the sensor");
  }
  Label(state, out);
}

BENCHMARK(CodecDecodeDemand)->ArgName("crumbs")->Arg(0)->Arg(1);
BENCHMARK(CodecDecodeDemandTree)->ArgName("crumbs")->Arg(0)->Arg(1);
BENCHMARK(SimdjsonDecodeDemand)->ArgName("crumbs")->Arg(0)->Arg(1);
BENCHMARK(CodecDecodeSensor)->ArgName("laser")->Arg(0)->Arg(1);
BENCHMARK(CodecDecodeSensorTree)->ArgName("laser")->Arg(0)->Arg(1);
BENCHMARK(SimdjsonDecodeSensor)->ArgName("laser")->Arg(0)->Arg(1);
BENCHMARK(ParseTreeCodec)->ArgName("sensor")->Arg(0)->Arg(1);
BENCHMARK(ParseTreeNlohmannPlain)->ArgName("sensor")->Arg(0)->Arg(1);
BENCHMARK(CodecEncodeSensor)->ArgName("laser")->Arg(0)->Arg(1);
BENCHMARK(NlohmannEncodeSensor)->ArgName("laser")->Arg(0)->Arg(1);

}  // namespace
}  // namespace arena::protocol

BENCHMARK_MAIN();
