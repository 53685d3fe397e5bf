// The codec on plain bytes: every message type, every malformed case PROTOCOL.md names.
#include "arena/protocol/codec.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "codec_internal.h"

namespace arena::protocol {
namespace {

using nlohmann::json;

ClientMessage MustDecodeClient(std::string_view line) {
  auto r = DecodeClient(line);
  EXPECT_TRUE(r.ok()) << line << "\n -> " << (r.ok() ? "" : r.error().message);
  return r.ok() ? r.value() : ClientMessage{Bye{}};
}

ServerMessage MustDecodeServer(std::string_view line) {
  auto r = DecodeServer(line);
  EXPECT_TRUE(r.ok()) << line << "\n -> " << (r.ok() ? "" : r.error().message);
  return r.ok() ? r.value() : ServerMessage{End{}};
}

DecodeError ClientError(std::string_view line) {
  auto r = DecodeClient(line);
  EXPECT_FALSE(r.ok()) << line;
  return r.ok() ? DecodeError{} : r.error();
}

DecodeError ServerError(std::string_view line) {
  auto r = DecodeServer(line);
  EXPECT_FALSE(r.ok()) << line;
  return r.ok() ? DecodeError{} : r.error();
}

CrumbDatagram SampleDatagram(int sender, std::uint32_t seq) {
  CrumbDatagram d;
  d.run = "run-7";
  d.sender = sender;
  d.seq = seq;
  d.part = 0;
  d.parts = 1;
  d.crumbs = {{1.5, 2.25, 0.5, 12.3}, {-3.0, 4.0, -3.141592653589793, 12.4}};
  return d;
}

Sensor FullSensor() {
  Sensor s;
  s.robot = 3;
  s.tick = 42;
  s.time_s = 4.2;
  s.position_m = std::array<double, 2>{1.25, -2.5};
  s.heading_rad = 3.141592653589793;
  s.speed_mps = 0.4;
  s.turn_rate_radps = -0.25;
  s.sonar_m = std::array<double, kSonarBeams>{0.5, 1.0, 2.0, 5.0, 4.5, 3.25, 0.75};
  std::array<double, kLaserBeams> laser{};
  for (std::size_t i = 0; i < kLaserBeams; ++i) laser[i] = 8.0 * std::sin(0.01 * static_cast<double>(i)) + 0.1;
  s.laser_m = laser;
  s.regions = std::array<bool, kRegionCount>{true, false, false, true, false, false, false, false};
  s.home_bearing_rad = -2.0;
  s.goal_bearing_rad = 0.785;
  s.loaded = true;
  s.stalled = false;
  s.deliveries = 2;
  s.crumbs_due = std::vector<DatagramId>{{1, 7}, {1, 8}, {4, 0}};
  return s;
}

std::vector<ServerMessage> SampleServerMessages() {
  Hello hello;
  hello.server = "arena-server 0.1.0";
  hello.capabilities = {"lockstep", "realtime", "crumbs", "laser", "multi_robot"};
  hello.mode = Mode::kRealtime;
  hello.tick_s = 0.1;
  hello.robots = 5;
  hello.free_robots = {0, 2, 4};
  hello.crumb_port = 47000;
  hello.crumb_address = "127.255.255.255";
  hello.run = "20240513-120000-4f2a";

  Welcome welcome{{0, 1}, Mode::kLockstep, 0, "r1", 5.0, std::string(64, 'a'), ""};
  Welcome shared{{2}, Mode::kLockstep, 0, "r1", 5.0, std::string(64, 'a'), "shm"};
  Error error{ErrorCode::kRobotTaken, "robot 3 is driven by another connection", 3, false};
  Error fatal{ErrorCode::kVersionMismatch, "version 2.0 is not compatible with 1.0", std::nullopt, true};
  Datagrams datagrams{{SampleDatagram(1, 7), SampleDatagram(2, 0)}};
  Sensor bare;
  bare.robot = 0;
  bare.tick = 0;
  return {hello, welcome, shared, FullSensor(), bare, error, fatal, datagrams, Datagrams{}, End{"time_limit", 1200}};
}

std::vector<ClientMessage> SampleClientMessages() {
  Join by_ids;
  by_ids.name = "ant";
  by_ids.robots = std::vector<int>{3, 1};
  Join by_count;
  by_count.name = "random \"walker\" \xc3\xa9";
  by_count.count = 4;
  Join shared;
  shared.count = 1;
  shared.transport = "shm";
  Demand plain{2, 17, 0.5, -0.125, std::nullopt};
  Demand with_crumbs{1, 17, 0.5, 0.0, std::vector<CrumbDatagram>{SampleDatagram(1, 7), SampleDatagram(1, 8)}};
  Demand empty_crumbs{1, 18, 0.0, 0.0, std::vector<CrumbDatagram>{}};
  Report report{2, {{"random_walk_fraction", 0.25}, {"crumbs_sent", 120}, {"odd \"name\"\n", -1e-9}}};
  return {by_ids, by_count, shared, plain, with_crumbs, empty_crumbs, Fetch{{{1, 7}, {2, 0}}}, Fetch{}, report, Bye{}};
}

// exact wire forms: these are the contract, as in PROTOCOL.md

TEST(Codec, EncodesDemandExactly) {
  EXPECT_EQ(Encode(ClientMessage{Demand{2, 17, 0.5, -0.125, std::nullopt}}),
            "{\"type\":\"demand\",\"robot\":2,\"tick\":17,\"speed_mps\":0.5,\"turn_rate_radps\":-0.125}\n");
  EXPECT_EQ(Encode(ClientMessage{Bye{}}), "{\"type\":\"bye\"}\n");
}

TEST(Codec, EncodesJoinExactly) {
  Join join;
  join.name = "ant";
  join.robots = std::vector<int>{3};
  EXPECT_EQ(Encode(ClientMessage{join}), "{\"type\":\"join\",\"protocol\":\"1.3\",\"name\":\"ant\",\"robots\":[3]}\n");
  join.robots.reset();
  join.count = 2;
  EXPECT_EQ(Encode(ClientMessage{join}), "{\"type\":\"join\",\"protocol\":\"1.3\",\"name\":\"ant\",\"count\":2}\n");
  join.transport = "shm";
  EXPECT_EQ(Encode(ClientMessage{join}),
            "{\"type\":\"join\",\"protocol\":\"1.3\",\"name\":\"ant\",\"count\":2,\"transport\":\"shm\"}\n");
}

TEST(Codec, EncodesSensorExactly) {
  Sensor s;
  s.robot = 1;
  s.tick = 3;
  s.time_s = 0.30000000000000004;
  s.position_m = std::array<double, 2>{1.0, 2.5};
  s.heading_rad = -0.0;
  s.sonar_m = std::array<double, kSonarBeams>{5, 5, 5, 0.5, 5, 5, 5};
  s.deliveries = 1;
  s.crumbs_due = std::vector<DatagramId>{{0, 4}};
  std::string out = "prefix|";
  EncodeSensor(s, out);
  EXPECT_EQ(out,
            "prefix|{\"type\":\"sensor\",\"robot\":1,\"tick\":3,\"time_s\":0.30000000000000004,"
            "\"position_m\":[1,2.5],\"heading_rad\":-0.0,\"sonar_m\":[5,5,5,0.5,5,5,5],"
            "\"loaded\":false,\"stalled\":false,\"deliveries\":1,\"crumbs_due\":[[0,4]]}\n");
}

TEST(Codec, EncodesErrorAndEndExactly) {
  EXPECT_EQ(
      Encode(ServerMessage{Error{ErrorCode::kStaleTick, "tick 4 is over", 2, false}}),
      "{\"type\":\"error\",\"code\":\"stale_tick\",\"message\":\"tick 4 is over\",\"robot\":2,\"fatal\":false}\n");
  EXPECT_EQ(Encode(ServerMessage{End{"shutdown", 9}}), "{\"type\":\"end\",\"reason\":\"shutdown\",\"tick\":9}\n");
}

// round trips

TEST(Codec, EveryServerMessageRoundTrips) {
  for (const ServerMessage& m : SampleServerMessages()) {
    const std::string line = Encode(m);
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1) << "one line only";
    EXPECT_TRUE(json::accept(line)) << line;
    EXPECT_EQ(MustDecodeServer(line), m) << line;
  }
}

TEST(Codec, EveryClientMessageRoundTrips) {
  for (const ClientMessage& m : SampleClientMessages()) {
    const std::string line = Encode(m);
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1) << "one line only";
    EXPECT_TRUE(json::accept(line)) << line;
    EXPECT_EQ(MustDecodeClient(line), m) << line;
  }
}

TEST(Codec, RandomDoublesRoundTripBitForBit) {
  std::mt19937_64 rng(5);
  auto random_double = [&] {
    while (true) {
      const std::uint64_t bits = rng();
      double d = 0;
      std::memcpy(&d, &bits, sizeof d);
      if (std::isfinite(d)) return d;
    }
  };
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int round = 0; round < 200; ++round) {
    Sensor s = FullSensor();
    s.time_s = std::abs(random_double());
    for (double& v : *s.laser_m) v = random_double();
    for (double& v : *s.sonar_m) v = random_double();
    s.heading_rad = random_double();
    std::string line;
    EncodeSensor(s, line);
    const auto back = std::get<Sensor>(MustDecodeServer(line));
    for (std::size_t i = 0; i < kLaserBeams; ++i) ASSERT_TRUE(same_bits((*back.laser_m)[i], (*s.laser_m)[i]));
    ASSERT_TRUE(same_bits(*back.heading_rad, *s.heading_rad));
    ASSERT_TRUE(same_bits(back.time_s, s.time_s));

    Demand d{1, round, random_double(), random_double(), std::nullopt};
    const auto dback = std::get<Demand>(MustDecodeClient(Encode(ClientMessage{d})));
    ASSERT_TRUE(same_bits(dback.speed_mps, d.speed_mps));
    ASSERT_TRUE(same_bits(dback.turn_rate_radps, d.turn_rate_radps));
  }
}

TEST(Codec, SensorOmitsAbsentFields) {
  Sensor s;
  s.robot = 4;
  s.tick = 10;
  s.time_s = 1.0;
  std::string line;
  EncodeSensor(s, line);
  const json j = json::parse(line);
  for (const char* key : {"position_m", "heading_rad", "speed_mps", "turn_rate_radps", "sonar_m", "laser_m", "regions",
                          "home_bearing_rad", "goal_bearing_rad", "crumbs_due"}) {
    EXPECT_FALSE(j.contains(key)) << key;
  }
  for (const char* key : {"type", "robot", "tick", "time_s", "loaded", "stalled", "deliveries"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

TEST(Codec, MessageTypesMatchTheWire) {
  for (const ServerMessage& m : SampleServerMessages()) {
    EXPECT_EQ(json::parse(Encode(m))["type"], std::string(MessageType(m)));
  }
  for (const ClientMessage& m : SampleClientMessages()) {
    EXPECT_EQ(json::parse(Encode(m))["type"], std::string(MessageType(m)));
  }
  // a bare struct converts to its variant
  EXPECT_EQ(Encode(Bye{}), "{\"type\":\"bye\"}\n");
  EXPECT_EQ(MessageType(End{}), "end");
}

TEST(Codec, EncodeToAppends) {
  std::string out = "x";
  EncodeTo(ServerMessage{End{"shutdown", 1}}, out);
  EncodeTo(ClientMessage{Bye{}}, out);
  EXPECT_EQ(out, "x{\"type\":\"end\",\"reason\":\"shutdown\",\"tick\":1}\n{\"type\":\"bye\"}\n");
}

TEST(Codec, NonFiniteValuesEncodeAsNullAndDoNotComeBack) {
  Demand d{0, 0, std::numeric_limits<double>::quiet_NaN(), 0.0, std::nullopt};
  const std::string line = Encode(ClientMessage{d});
  EXPECT_NE(line.find("\"speed_mps\":null"), std::string::npos);
  EXPECT_EQ(ClientError(line).code, ErrorCode::kBadField);

  // an optional reading that is not finite reads as absent
  Sensor s;
  s.heading_rad = std::numeric_limits<double>::infinity();
  std::string sl;
  EncodeSensor(s, sl);
  EXPECT_FALSE(std::get<Sensor>(MustDecodeServer(sl)).heading_rad.has_value());
}

// decoding details

TEST(Decode, AcceptsTerminatorsAndWhitespace) {
  EXPECT_TRUE(DecodeClient("{\"type\":\"bye\"}\n").ok());
  EXPECT_TRUE(DecodeClient("{\"type\":\"bye\"}\r\n").ok());
  EXPECT_TRUE(DecodeClient("  { \"type\" : \"bye\" }  ").ok());
  EXPECT_TRUE(
      DecodeClient(" {\"type\":\"demand\",\"robot\":0,\"tick\":0,\"speed_mps\":0,\"turn_rate_radps\":0}\r\n").ok());
}

TEST(Decode, IgnoresUnknownFields) {
  const auto m = MustDecodeClient(
      "{\"future\":{\"deep\":[1,{\"x\":null}]},\"type\":\"demand\",\"robot\":1,\"tick\":2,"
      "\"speed_mps\":0.3,\"turn_rate_radps\":0.1,\"hint\":\"\\u00e9\",\"flag\":true}");
  EXPECT_EQ(std::get<Demand>(m), (Demand{1, 2, 0.3, 0.1, std::nullopt}));
  const auto s =
      MustDecodeServer("{\"type\":\"end\",\"reason\":\"goal_window\",\"tick\":5,\"winner\":[3,4],\"stats\":{}}");
  EXPECT_EQ(std::get<End>(s), (End{"goal_window", 5}));
}

TEST(Decode, NullMeansAbsentForOptionalFieldsOnly) {
  const auto m = MustDecodeClient(
      "{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":null}");
  EXPECT_FALSE(std::get<Demand>(m).crumbs.has_value());
  const auto e = ClientError("{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":null,\"turn_rate_radps\":0}");
  EXPECT_EQ(e.code, ErrorCode::kBadField);
  EXPECT_EQ(e.message, "demand.speed_mps: expected a number, got null");
}

TEST(Decode, IntegralFloatsCountAsIntegers) {
  const auto m =
      MustDecodeClient("{\"type\":\"demand\",\"robot\":1.0,\"tick\":2e1,\"speed_mps\":1,\"turn_rate_radps\":0}");
  EXPECT_EQ(std::get<Demand>(m).robot, 1);
  EXPECT_EQ(std::get<Demand>(m).tick, 20);
}

TEST(Decode, FiniteOutOfRangeDemandsAreTheServersToClamp) {
  const auto m =
      MustDecodeClient("{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":1e300,\"turn_rate_radps\":-1e300}");
  EXPECT_EQ(std::get<Demand>(m).speed_mps, 1e300);
}

TEST(Decode, JoinAcceptsAnyMinorVersion) {
  const auto m = MustDecodeClient("{\"type\":\"join\",\"protocol\":\"1.7\",\"count\":2}");
  EXPECT_EQ(std::get<Join>(m).protocol, "1.7");
  EXPECT_EQ(std::get<Join>(m).name, "");
  EXPECT_EQ(std::get<Join>(m).count, 2);
}

TEST(Decode, UnknownErrorCodeReadsAsInternal) {
  const auto m = MustDecodeServer("{\"type\":\"error\",\"code\":\"quota_exceeded\",\"message\":\"m\",\"fatal\":true}");
  EXPECT_EQ(std::get<Error>(m).code, ErrorCode::kInternal);
  EXPECT_TRUE(std::get<Error>(m).fatal);
}

TEST(Decode, ErrorCodesHaveWireNames) {
  for (int i = 0; i <= static_cast<int>(ErrorCode::kInternal); ++i) {
    const auto code = static_cast<ErrorCode>(i);
    EXPECT_EQ(FromString<ErrorCode>(ToString(code)), code);
  }
  EXPECT_EQ(ToString(ErrorCode::kMalformedJson), "malformed_json");
  EXPECT_EQ(ToString(ErrorCode::kStaleTick), "stale_tick");
  EXPECT_EQ(FromString<ErrorCode>("Bad_Field"), std::nullopt);
  EXPECT_EQ(FromString<Mode>("realtime"), Mode::kRealtime);
  EXPECT_EQ(FromString<Mode>("fast"), std::nullopt);
}

TEST(Decode, ParsesVersions) {
  EXPECT_EQ(ParseVersion("1.0"), (Version{1, 0}));
  EXPECT_EQ(ParseVersion("12.345"), (Version{12, 345}));
  for (const char* bad : {"", "1", "1.", ".0", "1.0.0", "a.b", "+1.0", "1.-0", " 1.0", "1234567890.0"}) {
    EXPECT_EQ(ParseVersion(bad), std::nullopt) << bad;
  }
  EXPECT_TRUE(IsCompatible({1, 9}));
  EXPECT_FALSE(IsCompatible({2, 0}));
  EXPECT_EQ(ParseVersion(kVersion), (Version{kVersionMajor, kVersionMinor}))
      << "the text sent is the version's numbers";
}

// malformed input: code and the field the message names

struct BadCase {
  const char* line;
  ErrorCode code;
  const char* message;  // a substring the message must contain
};

void ExpectClientErrors(const std::vector<BadCase>& cases) {
  for (const BadCase& c : cases) {
    const DecodeError e = ClientError(c.line);
    EXPECT_EQ(e.code, c.code) << c.line << "\n -> " << ToString(e.code) << ": " << e.message;
    EXPECT_NE(e.message.find(c.message), std::string::npos) << c.line << "\n -> " << e.message;
  }
}

void ExpectServerErrors(const std::vector<BadCase>& cases) {
  for (const BadCase& c : cases) {
    const DecodeError e = ServerError(c.line);
    EXPECT_EQ(e.code, c.code) << c.line << "\n -> " << ToString(e.code) << ": " << e.message;
    EXPECT_NE(e.message.find(c.message), std::string::npos) << c.line << "\n -> " << e.message;
  }
}

TEST(DecodeErrors, Envelope) {
  ExpectClientErrors({
      {"", ErrorCode::kMalformedJson, "malformed JSON"},
      {"{\"type\":\"bye\"", ErrorCode::kMalformedJson, "at byte 13"},
      {"hello", ErrorCode::kMalformedJson, "malformed JSON"},
      {"{\"type\":\"bye\"}{}", ErrorCode::kMalformedJson, "after the JSON value"},
      {"[{\"type\":\"bye\"}]", ErrorCode::kMalformedJson, "expected a JSON object, got array"},
      {"\"bye\"", ErrorCode::kMalformedJson, "got string"},
      {"{}", ErrorCode::kMissingField, "type: missing field"},
      {"{\"type\":7}", ErrorCode::kBadField, "type: expected a string, got number"},
      {"{\"type\":\"dance\"}", ErrorCode::kUnknownType, "\"dance\""},
      {"{\"type\":\"sensor\",\"robot\":1}", ErrorCode::kUnknownType, "client"},
      {"{\"type\":\"bye\",\"x\":NaN}", ErrorCode::kMalformedJson, "malformed JSON"},
      {"{\"type\":\"bye\",\"x\":Infinity}", ErrorCode::kMalformedJson, "malformed JSON"},
      {"{\"type\":\"bye\",\"x\":\"\xff\"}", ErrorCode::kMalformedJson, "UTF-8"},
      {"{\"type\":\"bye\"}\n{\"type\":\"bye\"}", ErrorCode::kMalformedJson, "after the JSON value"},
  });
  ExpectServerErrors({
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":0,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kUnknownType,
       "server"},
  });
}

TEST(DecodeErrors, Demand) {
  const std::string ok = "\"type\":\"demand\",\"robot\":1,\"tick\":2";
  ExpectClientErrors({
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":\"fast\",\"turn_rate_radps\":0}",
       ErrorCode::kBadField, "demand.speed_mps: expected a number, got string"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":1e400,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.speed_mps: number is not finite"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":-1e400}", ErrorCode::kBadField,
       "demand.turn_rate_radps: number is not finite"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":0}", ErrorCode::kMissingField,
       "demand.turn_rate_radps: missing field"},
      {"{\"type\":\"demand\",\"robot\":1,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kMissingField,
       "demand.tick: missing field"},
      {"{\"type\":\"demand\",\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kMissingField,
       "demand.robot: missing field"},
      {"{\"type\":\"demand\",\"robot\":-1,\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.robot: must be >= 0, got -1"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":-5,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.tick: must be >= 0"},
      {"{\"type\":\"demand\",\"robot\":1.5,\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.robot: expected an integer, got 1.5"},
      {"{\"type\":\"demand\",\"robot\":2147483648,\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":0}",
       ErrorCode::kBadField, "demand.robot: must be <= 2147483647"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":9223372036854775808,\"speed_mps\":0,\"turn_rate_radps\":0}",
       ErrorCode::kBadField, "demand.tick"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":1e400,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.tick: number is not finite"},
      {"{\"type\":\"demand\",\"robot\":\"1\",\"tick\":2,\"speed_mps\":0,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.robot: expected an integer, got string"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":[0],\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "demand.speed_mps: expected a number, got array"},
      {"{\"type\":\"demand\",\"robot\":1,\"tick\":2,\"speed_mps\":true,\"turn_rate_radps\":0}", ErrorCode::kBadField,
       "got boolean"},
      {("{" + ok + ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":{}}").c_str(), ErrorCode::kBadField,
       "demand.crumbs: expected an array, got object"},
      {("{" + ok +
        ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\","
        "\"sender\":2,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[]}]}")
           .c_str(),
       ErrorCode::kBadField, "demand.crumbs[0].sender: must equal demand.robot (1), got 2"},
      {("{" + ok +
        ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[{\"type\":\"crumbs\",\"v\":2,\"run\":\"r\","
        "\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[]}]}")
           .c_str(),
       ErrorCode::kBadField, "demand.crumbs[0].v: datagram version 2"},
      {("{" + ok +
        ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\","
        "\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3]]}]}")
           .c_str(),
       ErrorCode::kBadField, "demand.crumbs[0].crumbs[0]: expected 4 numbers"},
      {("{" + ok +
        ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\","
        "\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3,1e999]]}]}")
           .c_str(),
       ErrorCode::kBadField, "demand.crumbs[0].crumbs[0][3]: number is not finite"},
      {("{" + ok +
        ",\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\","
        "\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1}]}")
           .c_str(),
       ErrorCode::kMissingField, "demand.crumbs[0].crumbs: missing field"},
  });
}

TEST(DecodeErrors, Join) {
  ExpectClientErrors({
      {"{\"type\":\"join\",\"protocol\":\"2.0\",\"count\":1}", ErrorCode::kVersionMismatch, "join.protocol"},
      {"{\"type\":\"join\",\"protocol\":\"0.9\",\"robots\":\"all\"}", ErrorCode::kVersionMismatch, "join.protocol"},
      {"{\"type\":\"join\",\"protocol\":\"one\",\"count\":1}", ErrorCode::kBadField,
       "join.protocol: expected \"MAJOR.MINOR\""},
      {"{\"type\":\"join\",\"protocol\":1.0,\"count\":1}", ErrorCode::kBadField, "join.protocol: expected a string"},
      {"{\"type\":\"join\",\"count\":1}", ErrorCode::kMissingField, "join.protocol: missing field"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\"}", ErrorCode::kMissingField, "join: missing field robots (or count)"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"robots\":[1],\"count\":1}", ErrorCode::kBadField, "not both"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"count\":0}", ErrorCode::kBadField, "join.count: must be >= 1"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"count\":\"2\"}", ErrorCode::kBadField,
       "join.count: expected an integer"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"robots\":[]}", ErrorCode::kBadField,
       "join.robots: must name at least one"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"robots\":[1,2,1]}", ErrorCode::kBadField,
       "join.robots[2]: robot 1 is listed twice"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"robots\":[0,-3]}", ErrorCode::kBadField,
       "join.robots[1]: must be >= 0"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"robots\":3}", ErrorCode::kBadField, "join.robots: expected an array"},
      {"{\"type\":\"join\",\"protocol\":\"1.3\",\"count\":1,\"transport\":\"pipe\"}", ErrorCode::kBadField,
       "join.transport: expected \"shm\" or \"socket\""},
      {"{\"type\":\"join\",\"protocol\":\"1.3\",\"count\":1,\"transport\":1}", ErrorCode::kBadField,
       "join.transport: expected a string"},
      {"{\"type\":\"join\",\"protocol\":\"1.0\",\"name\":5,\"count\":1}", ErrorCode::kBadField,
       "join.name: expected a string"},
  });
}

TEST(DecodeErrors, FetchAndReport) {
  ExpectClientErrors({
      {"{\"type\":\"fetch\"}", ErrorCode::kMissingField, "fetch.ids: missing field"},
      {"{\"type\":\"fetch\",\"ids\":[[1]]}", ErrorCode::kBadField, "fetch.ids[0]: expected [sender, seq]"},
      {"{\"type\":\"fetch\",\"ids\":[[1,2,3]]}", ErrorCode::kBadField, "fetch.ids[0]"},
      {"{\"type\":\"fetch\",\"ids\":[[1,4294967296]]}", ErrorCode::kBadField, "fetch.ids[0][1]: must be <= 4294967295"},
      {"{\"type\":\"fetch\",\"ids\":[[-1,0]]}", ErrorCode::kBadField, "fetch.ids[0][0]: must be >= 0"},
      {"{\"type\":\"fetch\",\"ids\":[{\"sender\":1,\"seq\":2}]}", ErrorCode::kBadField,
       "fetch.ids[0]: expected an array"},
      {"{\"type\":\"report\",\"robot\":1,\"values\":{\"a\":\"x\"}}", ErrorCode::kBadField,
       "report.values.a: expected a number"},
      {"{\"type\":\"report\",\"robot\":1,\"values\":{\"a\":{\"b\":1}}}", ErrorCode::kBadField, "report.values.a"},
      {"{\"type\":\"report\",\"robot\":1,\"values\":{\"a\":1e400}}", ErrorCode::kBadField,
       "report.values.a: number is not finite"},
      {"{\"type\":\"report\",\"robot\":1,\"values\":[1]}", ErrorCode::kBadField, "report.values: expected an object"},
      {"{\"type\":\"report\",\"values\":{}}", ErrorCode::kMissingField, "report.robot: missing field"},
  });
}

TEST(DecodeErrors, Sensor) {
  const std::string head =
      "{\"type\":\"sensor\",\"robot\":1,\"tick\":2,\"time_s\":0.2,\"loaded\":false,\"stalled\":false,\"deliveries\":0";
  auto with = [&](const std::string& extra) { return head + "," + extra + "}"; };
  std::string laser360 = "\"laser_m\":[";
  for (int i = 0; i < 360; ++i) laser360 += (i ? ",1" : "1");
  laser360 += "]";
  const std::string c1 = with("\"sonar_m\":[1,2,3,4,5,6]");
  const std::string c2 = with("\"sonar_m\":[1,2,3,4,5,6,7,8]");
  const std::string c3 = with("\"sonar_m\":[1,2,3,\"4\",5,6,7]");
  const std::string c4 = with(laser360);
  const std::string c5 = with("\"regions\":[true,false,false,false,false,false,false,0]");
  const std::string c6 = with("\"regions\":[true]");
  const std::string c7 = with("\"position_m\":[1,2,3]");
  const std::string c8 = with("\"position_m\":{\"x\":1,\"y\":2}");
  const std::string c9 = with("\"heading_rad\":1e400");
  const std::string c10 = with("\"crumbs_due\":[[1,2],[3]]");
  const std::string c11 = with("\"goal_bearing_rad\":\"north\"");
  ExpectServerErrors({
      {c1.c_str(), ErrorCode::kBadField, "sensor.sonar_m: expected 7 numbers, got 6"},
      {c2.c_str(), ErrorCode::kBadField, "sensor.sonar_m: expected 7 numbers, got 8"},
      {c3.c_str(), ErrorCode::kBadField, "sensor.sonar_m[3]: expected a number, got string"},
      {c4.c_str(), ErrorCode::kBadField, "sensor.laser_m: expected 361 numbers, got 360"},
      {c5.c_str(), ErrorCode::kBadField, "sensor.regions[7]: expected a boolean, got number"},
      {c6.c_str(), ErrorCode::kBadField, "sensor.regions: expected 8 booleans, got 1"},
      {c7.c_str(), ErrorCode::kBadField, "sensor.position_m: expected 2 numbers [x, y], got 3"},
      {c8.c_str(), ErrorCode::kBadField, "sensor.position_m: expected an array"},
      {c9.c_str(), ErrorCode::kBadField, "sensor.heading_rad: number is not finite"},
      {c10.c_str(), ErrorCode::kBadField, "sensor.crumbs_due[1]"},
      {c11.c_str(), ErrorCode::kBadField, "sensor.goal_bearing_rad"},
      {"{\"type\":\"sensor\",\"robot\":1,\"tick\":2,\"time_s\":0.2,\"stalled\":false,\"deliveries\":0}",
       ErrorCode::kMissingField, "sensor.loaded: missing field"},
      {"{\"type\":\"sensor\",\"robot\":1,\"tick\":2,\"time_s\":-1,\"loaded\":false,\"stalled\":false,\"deliveries\":0}",
       ErrorCode::kBadField, "sensor.time_s: must be >= 0"},
      {"{\"type\":\"sensor\",\"robot\":1,\"tick\":-2,\"time_s\":1,\"loaded\":false,\"stalled\":false,\"deliveries\":0}",
       ErrorCode::kBadField, "sensor.tick: must be >= 0"},
      {"{\"type\":\"sensor\",\"robot\":1,\"tick\":2,\"time_s\":1,\"loaded\":0,\"stalled\":false,\"deliveries\":0}",
       ErrorCode::kBadField, "sensor.loaded: expected a boolean, got number"},
  });
}

TEST(DecodeErrors, OtherServerMessages) {
  ExpectServerErrors({
      {"{\"type\":\"hello\",\"protocol\":\"2.1\"}", ErrorCode::kVersionMismatch, "hello.protocol"},
      {"{\"type\":\"hello\",\"protocol\":\"1.0\"}", ErrorCode::kMissingField, "hello.server: missing field"},
      {"{\"type\":\"welcome\",\"robots\":[0],\"mode\":\"turbo\",\"tick\":0,\"run\":\"r\",\"deadline_s\":5}",
       ErrorCode::kBadField, "welcome.mode: expected \"lockstep\" or \"realtime\", got \"turbo\""},
      {"{\"type\":\"welcome\",\"robots\":[0],\"mode\":\"lockstep\",\"tick\":0,\"run\":\"r\",\"deadline_s\":-5}",
       ErrorCode::kBadField, "welcome.deadline_s: must be >= 0"},
      {"{\"type\":\"error\",\"code\":5,\"message\":\"m\",\"fatal\":true}", ErrorCode::kBadField,
       "error.code: expected a string"},
      {"{\"type\":\"error\",\"code\":\"internal\",\"message\":\"m\"}", ErrorCode::kMissingField,
       "error.fatal: missing field"},
      {"{\"type\":\"datagrams\",\"items\":[{\"type\":\"other\"}]}", ErrorCode::kBadField, "datagrams.items[0].type"},
      {"{\"type\":\"end\",\"reason\":\"x\"}", ErrorCode::kMissingField, "end.tick: missing field"},
  });
}

TEST(DecodeErrors, LineTooLong) {
  std::string line = "{\"type\":\"bye\",\"pad\":\"";
  line += std::string(kMaxLineBytes - line.size() - 2, 'x');
  line += "\"}";
  ASSERT_EQ(line.size(), kMaxLineBytes);
  EXPECT_TRUE(DecodeClient(line).ok());
  EXPECT_TRUE(DecodeClient(line + "\r\n").ok());
  line.insert(5, " ");
  EXPECT_EQ(ClientError(line).code, ErrorCode::kLineTooLong);
  EXPECT_EQ(ServerError(line).code, ErrorCode::kLineTooLong);
}

TEST(DecodeErrors, DeepNesting) {
  std::string deep = "{\"type\":\"bye\",\"x\":" + std::string(5000, '[') + std::string(5000, ']') + "}";
  EXPECT_EQ(ClientError(deep).code, ErrorCode::kMalformedJson);
  std::string deepest(kMaxLineBytes, '[');
  EXPECT_EQ(ClientError(deepest).code, ErrorCode::kMalformedJson);
  EXPECT_EQ(ServerError(deepest).code, ErrorCode::kMalformedJson);
}

// the fast path for demands must agree with the general decoder on every input

void ExpectFastPathAgrees(const std::string& line) {
  const auto general = detail::DecodeClientGeneralForTest(line);
  Demand fast;
  if (detail::FastDecodeDemandForTest(line, fast)) {
    ASSERT_TRUE(general.ok()) << "fast path accepted what the general decoder refuses: " << line << "\n -> "
                              << general.error().message;
    const Demand& slow = std::get<Demand>(general.value());
    ASSERT_EQ(fast, slow) << line;
    ASSERT_EQ(std::signbit(fast.speed_mps), std::signbit(slow.speed_mps)) << line;
    ASSERT_EQ(std::signbit(fast.turn_rate_radps), std::signbit(slow.turn_rate_radps)) << line;
  }
  // and the public decoder gives the general answer either way
  const auto pub = DecodeClient(line);
  ASSERT_EQ(pub.ok(), general.ok()) << line;
  if (pub.ok()) {
    ASSERT_EQ(pub.value(), general.value()) << line;
  } else {
    ASSERT_EQ(pub.error(), general.error()) << line;
  }
}

TEST(DemandFastPath, TakesTheCommonCase) {
  Demand d;
  EXPECT_TRUE(detail::FastDecodeDemandForTest(
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0.5,\"turn_rate_radps\":-0.25}", d));
  EXPECT_EQ(d, (Demand{3, 17, 0.5, -0.25, std::nullopt}));
  // nested values, even in unknown fields, are left to the general decoder
  EXPECT_FALSE(detail::FastDecodeDemandForTest(
      " { \"tick\" : 1 , "
      "\"x\":null,\"speed_mps\":-0,\"robot\":0,\"y\":[],\"turn_rate_radps\":1E-3,\"type\":\"demand\"} ",
      d));
  EXPECT_TRUE(detail::FastDecodeDemandForTest(
      " { \"tick\" : 1 , \"x\":null,\"speed_mps\":-0,\"robot\":0,\"turn_rate_radps\":1E-3,\"type\":\"demand\"} ", d));
  EXPECT_TRUE(std::signbit(d.speed_mps));
}

TEST(DemandFastPath, AgreesWithGeneralDecoderOnVariants) {
  const std::vector<std::string> lines = {
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0.5,\"turn_rate_radps\":-0.25}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0.5,\"turn_rate_radps\":-0.25,\"robot\":4}",
      "{\"type\":\"demand\",\"type\":\"bye\"}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":-0,\"turn_rate_radps\":-0.0}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":1e-400,\"turn_rate_radps\":-1e-400}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":1e400,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":03,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0,}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0} x",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":null}",
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0,\"crumbs\":[]}",
      "{\"type\":\"dem\\u0061nd\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"typ\\u0065\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":3.0,\"tick\":17,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":-0,\"tick\":0,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":2147483647,\"tick\":9223372036854775807,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":2147483648,\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":9223372036854775808,\"speed_mps\":0,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0,\"note\":\"\xff\"}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0,\"note\":\"a\tb\"}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0,\"n\":nulL}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0,\"turn_rate_radps\":0,\"n\":true,\"n\":false}",
      "{\"type\":\"demand\" \"robot\":1}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0.1.2,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":123456789012345678901234567890,\"turn_rate_radps\":0}",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0.1,\"turn_rate_radps\":0}\n",
      "\t{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0.1,\"turn_rate_radps\":0}\r\n",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0.1,\"turn_rate_radps\":0}\n\n",
      "{\"type\":\"demand\",\"robot\":1,\"tick\":1,\"speed_mps\":0.1,\"turn_rate_radps\":0",
      "{\"type\":\"demand\"}",
      "{}",
      "",
  };
  for (const std::string& line : lines) ExpectFastPathAgrees(line);
}

// 1 to 3 random deletions, insertions or replacements, from characters that JSON and the
// messages' field names are made of
std::string Mutated(const std::string& base, std::mt19937& rng) {
  const std::string alphabet = "{}[]\":,.-+eE0123456789 tfnrulasedmpy\\\xc3\xff";
  std::string line = base;
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = rng() % (line.size() + 1);
    switch (rng() % 3) {
      case 0:
        if (at < line.size()) line.erase(at, 1);
        break;
      case 1:
        line.insert(at, 1, alphabet[rng() % alphabet.size()]);
        break;
      default:
        if (at < line.size()) line[at] = alphabet[rng() % alphabet.size()];
    }
  }
  return line;
}

TEST(DemandFastPath, AgreesWithGeneralDecoderOnMutations) {
  std::mt19937 rng(2024);
  const std::string base =
      "{\"type\":\"demand\",\"robot\":12,\"tick\":3456,\"speed_mps\":0.123456789,\"turn_rate_radps\":-1.5e-3,"
      "\"extra\":\"ok\",\"flag\":false,\"none\":null}";
  int fast_taken = 0;
  for (int round = 0; round < 30000; ++round) {
    const std::string line = Mutated(base, rng);
    Demand d;
    fast_taken += detail::FastDecodeDemandForTest(line, d) ? 1 : 0;
    ExpectFastPathAgrees(line);
    if (HasFatalFailure()) return;
  }
  // the mutations must leave enough valid demands for the comparison to mean something
  EXPECT_GT(fast_taken, 1000);
}

// the fast path for sensor messages must agree with the general decoder on every input

void ExpectSensorFastPathAgrees(const std::string& line) {
  const auto general = detail::DecodeServerGeneralForTest(line);
  Sensor fast;
  if (detail::FastDecodeSensorForTest(line, fast)) {
    ASSERT_TRUE(general.ok()) << "fast path accepted what the general decoder refuses: " << line << "\n -> "
                              << general.error().message;
    // compared as encoded text too, which keeps the sign of a zero
    ASSERT_EQ(ServerMessage{fast}, general.value()) << line;
    ASSERT_EQ(Encode(ServerMessage{fast}), Encode(general.value())) << line;
  }
  const auto pub = DecodeServer(line);
  ASSERT_EQ(pub.ok(), general.ok()) << line;
  if (pub.ok()) {
    ASSERT_EQ(pub.value(), general.value()) << line;
  } else {
    ASSERT_EQ(pub.error(), general.error()) << line;
  }
}

TEST(SensorFastPath, TakesWhatTheServerSends) {
  Sensor bare;
  Sensor negative_zero = FullSensor();
  negative_zero.speed_mps = -0.0;
  negative_zero.failed = true;
  negative_zero.crumbs_due = std::vector<DatagramId>{};
  // a robot at rest: its encoders read a few micrometres per second, written with exponents
  Sensor creeping = FullSensor();
  creeping.speed_mps = -7.987001893023957e-05;
  creeping.turn_rate_radps = 3.1e-06;
  creeping.heading_rad = -1e-07;
  for (const Sensor& s : {FullSensor(), bare, negative_zero, creeping}) {
    std::string line;
    EncodeSensor(s, line);
    Sensor fast;
    ASSERT_TRUE(detail::FastDecodeSensorForTest(line, fast)) << line;
    EXPECT_EQ(fast, s);
    EXPECT_EQ(std::signbit(fast.speed_mps.value_or(1.0)), std::signbit(s.speed_mps.value_or(1.0)));
    ExpectSensorFastPathAgrees(line);
  }
  // other server messages are the general decoder's
  for (const ServerMessage& m : SampleServerMessages()) {
    Sensor fast;
    EXPECT_EQ(detail::FastDecodeSensorForTest(Encode(m), fast), std::holds_alternative<Sensor>(m)) << Encode(m);
  }
}

TEST(SensorFastPath, AgreesWithGeneralDecoderOnVariants) {
  const std::string head = "{\"type\":\"sensor\",\"robot\":3,\"tick\":17,\"time_s\":1.7,";
  const std::string task = "\"loaded\":false,\"stalled\":true,\"deliveries\":2";
  const std::vector<std::string> tails = {
      task + "}",
      task + ",\"robot\":4}",
      task + ",\"heading_rad\":null}",
      task + ",\"heading_rad\":1,\"heading_rad\":null}",
      task + ",\"heading_rad\":\"north\"}",
      task + ",\"heading_rad\":1e400}",
      task + ",\"heading_rad\":-0}",
      task + ",\"heading_rad\":-1e-0}",
      task + ",\"heading_rad\":2E-05,\"speed_mps\":-0}",
      task + ",\"sonar_m\":[1,2,3,4,5,6]}",
      task + ",\"sonar_m\":[1,2,3,4,5,6,7]}",
      task + ",\"sonar_m\":[1,2,3,4,5,6,null]}",
      task + ",\"sonar_m\":null}",
      task + ",\"position_m\":[1.5,-0.0]}",
      task + ",\"position_m\":{\"x\":1}}",
      task + ",\"regions\":[true,false,false,false,false,false,false,false]}",
      task + ",\"regions\":[true,false,false,false,false,false,false,0]}",
      task + ",\"regions\":[true,false]}",
      task + ",\"regions\":true}",
      task + ",\"failed\":null}",
      task + ",\"failed\":true}",
      task + ",\"failed\":1}",
      task + ",\"crumbs_due\":[[1,2],[3,4294967295]]}",
      task + ",\"crumbs_due\":[[1,2],[3,4294967296]]}",
      task + ",\"crumbs_due\":[[1,2,3]]}",
      task + ",\"crumbs_due\":[[1.0,2]]}",
      task + ",\"crumbs_due\":[]}",
      task + ",\"crumbs_due\":null}",
      task + ",\"crumbs_due\":{}}",
      task + ",\"unknown\":{\"nested\":[1,2]}}",
      task + ",\"deliveries\":3}",
      "\"loaded\":false,\"stalled\":true}",
      "\"loaded\":null,\"stalled\":true,\"deliveries\":2}",
      "\"loaded\":false,\"stalled\":true,\"deliveries\":2.0}",
      "\"loaded\":false,\"stalled\":true,\"deliveries\":-1}",
      "\"loaded\":false,\"stalled\":true,\"deliveries\":2147483648}",
      task + "} x",
      task + ",}",
      task,
  };
  for (const std::string& tail : tails) ExpectSensorFastPathAgrees(head + tail);
  for (const std::string& line : {
           "{\"type\":\"sensor\",\"robot\":3.0,\"tick\":1,\"time_s\":0," + task + "}",
           "{\"type\":\"sensor\",\"robot\":-0,\"tick\":1,\"time_s\":0," + task + "}",
           "{\"type\":\"sensor\",\"robot\":1,\"tick\":9223372036854775808,\"time_s\":0," + task + "}",
           "{\"type\":\"sensor\",\"robot\":1,\"tick\":1,\"time_s\":-0.5," + task + "}",
           "{\"type\":\"sensor\",\"robot\":1,\"tick\":1,\"time_s\":-0.0," + task + "}",
           "{\"type\":\"sens\\u006fr\",\"robot\":1,\"tick\":1,\"time_s\":0," + task + "}",
           "{\"type\":\"end\",\"robot\":1,\"tick\":1,\"time_s\":0," + task + "}",
           "{\"robot\":1,\"tick\":1,\"time_s\":0," + task + "}",
           std::string("[1,2]"),
           std::string(""),
       })
    ExpectSensorFastPathAgrees(line);
}

TEST(SensorFastPath, AgreesWithGeneralDecoderOnMutations) {
  std::mt19937 rng(2026);
  Sensor s = FullSensor();
  s.laser_m.reset();
  std::string base;
  EncodeSensor(s, base);
  int fast_taken = 0;
  for (int round = 0; round < 20000; ++round) {
    const std::string line = Mutated(base, rng);
    Sensor d;
    fast_taken += detail::FastDecodeSensorForTest(line, d) ? 1 : 0;
    ExpectSensorFastPathAgrees(line);
    if (HasFatalFailure()) return;
  }
  // the mutations must leave enough valid messages for the comparison to mean something
  EXPECT_GT(fast_taken, 1000);
}

// robustness: garbage in, typed errors out, never an exception or a crash

TEST(Robustness, GarbageNeverThrows) {
  std::mt19937 rng(77);
  std::vector<std::string> seeds;
  for (const auto& m : SampleServerMessages()) seeds.push_back(Encode(m));
  for (const auto& m : SampleClientMessages()) seeds.push_back(Encode(m));
  for (int round = 0; round < 20000; ++round) {
    std::string line;
    if (round % 4 == 0) {
      const int n = static_cast<int>(rng() % 64);
      for (int i = 0; i < n; ++i) line += static_cast<char>(rng() & 0xFF);
    } else {
      line = seeds[rng() % seeds.size()];
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !line.empty(); ++e) {
        const std::size_t at = rng() % line.size();
        switch (rng() % 4) {
          case 0:
            line.erase(at, 1 + rng() % 8);
            break;
          case 1:
            line.insert(at, 1, static_cast<char>(rng() & 0xFF));
            break;
          case 2:
            line[at] = static_cast<char>(rng() & 0xFF);
            break;
          default:
            line.insert(at, line.substr(rng() % line.size(), rng() % 16));
            break;
        }
      }
    }
    // decoders must not throw; a success must survive re-encoding unchanged
    DecodeResult<ClientMessage> c = DecodeClient(line);
    DecodeResult<ServerMessage> s = DecodeServer(line);
    if (c.ok()) {
      const auto again = DecodeClient(Encode(c.value()));
      ASSERT_TRUE(again.ok()) << line;
      ASSERT_EQ(again.value(), c.value()) << line;
    } else {
      ASSERT_FALSE(c.error().message.empty());
    }
    if (s.ok()) {
      const auto again = DecodeServer(Encode(s.value()));
      ASSERT_TRUE(again.ok()) << line;
      ASSERT_EQ(again.value(), s.value()) << line;
    } else {
      ASSERT_FALSE(s.error().message.empty());
    }
  }
}

// speed: not a benchmark, a guard against a pathological regression

TEST(Speed, SensorEncodingAndDemandDecodingAreCheap) {
  using Clock = std::chrono::steady_clock;
  const Sensor sensor = FullSensor();
  std::string out;
  constexpr int kSensors = 2000;
  auto t0 = Clock::now();
  std::size_t bytes = 0;
  for (int i = 0; i < kSensors; ++i) {
    out.clear();
    EncodeSensor(sensor, out);
    bytes += out.size();
  }
  const double sensor_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kSensors;

  const std::string demand =
      "{\"type\":\"demand\",\"robot\":3,\"tick\":17,\"speed_mps\":0.5,\"turn_rate_radps\":-0.25}";
  constexpr int kDemands = 100000;
  t0 = Clock::now();
  int ok = 0;
  for (int i = 0; i < kDemands; ++i) ok += DecodeClient(demand).ok() ? 1 : 0;
  const double demand_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kDemands;

  t0 = Clock::now();
  for (int i = 0; i < kDemands / 10; ++i) ok += detail::DecodeClientGeneralForTest(demand).ok() ? 1 : 0;
  const double general_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / (kDemands / 10);

  t0 = Clock::now();
  for (int i = 0; i < kSensors; ++i) ok += DecodeServer(out).ok() ? 1 : 0;
  const double sensor_decode_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kSensors;

  EXPECT_EQ(ok, kDemands + kDemands / 10 + kSensors);
  std::printf("sensor with laser: %zu bytes, encode %.2f us, decode %.2f us; demand decode %.3f us (general %.3f us)\n",
              bytes / kSensors, sensor_us, sensor_decode_us, demand_us, general_us);
  RecordProperty("sensor_encode_us", std::to_string(sensor_us));
  RecordProperty("demand_decode_us", std::to_string(demand_us));
  EXPECT_LT(sensor_us, 1000.0);
  EXPECT_LT(demand_us, 50.0);
}

}  // namespace
}  // namespace arena::protocol
