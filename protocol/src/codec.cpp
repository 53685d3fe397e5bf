#include "arena/protocol/codec.h"

#include <simdjson.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <exception>
#include <set>
#include <system_error>
#include <utility>

#include "codec_internal.h"
#include "json.h"

namespace arena::protocol {

using detail::AppendDouble;
using detail::AppendInt;
using detail::AppendString;
using detail::AppendUint;
using detail::Fail;
using detail::Find;
using detail::Json;
using detail::Need;
using detail::ObjectWriter;
using detail::Path;

namespace {

constexpr std::string_view kErrorCodeNames[] = {
    "malformed_json", "unknown_type", "missing_field", "bad_field",      "line_too_long", "version_mismatch",
    "no_such_robot",  "robot_taken",  "not_joined",    "already_joined", "not_owner",     "rate_limited",
    "server_full",    "stale_tick",   "robot_failed",  "internal",
};
static_assert(std::size(kErrorCodeNames) == static_cast<std::size_t>(ErrorCode::kInternal) + 1);

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// encoding helpers

void AppendIntArray(std::string& out, const std::vector<int>& values) {
  out += '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ',';
    AppendInt(out, values[i]);
  }
  out += ']';
}

void AppendDoubleArray(std::string& out, const double* values, std::size_t n) {
  out += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) out += ',';
    AppendDouble(out, values[i]);
  }
  out += ']';
}

void AppendMode(std::string& out, Mode mode) {
  out += '"';
  out += ToString(mode);
  out += '"';
}

void EncodeHello(const Hello& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"hello\"";
  AppendString(w.Key("protocol"), m.protocol);
  AppendString(w.Key("server"), m.server);
  std::string& caps = w.Key("capabilities");
  caps += '[';
  for (std::size_t i = 0; i < m.capabilities.size(); ++i) {
    if (i > 0) caps += ',';
    AppendString(caps, m.capabilities[i]);
  }
  caps += ']';
  AppendMode(w.Key("mode"), m.mode);
  AppendDouble(w.Key("tick_s"), m.tick_s);
  AppendInt(w.Key("robots"), m.robots);
  AppendIntArray(w.Key("free_robots"), m.free_robots);
  AppendInt(w.Key("crumb_port"), m.crumb_port);
  AppendString(w.Key("crumb_address"), m.crumb_address);
  AppendString(w.Key("run"), m.run);
  AppendInt(w.Key("max_line_bytes"), m.max_line_bytes);
  w.Close();
}

void EncodeWelcome(const Welcome& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"welcome\"";
  AppendIntArray(w.Key("robots"), m.robots);
  AppendMode(w.Key("mode"), m.mode);
  AppendInt(w.Key("tick"), m.tick);
  AppendString(w.Key("run"), m.run);
  AppendDouble(w.Key("deadline_s"), m.deadline_s);
  if (!m.crumb_key.empty()) AppendString(w.Key("crumb_key"), m.crumb_key);
  if (!m.transport.empty()) AppendString(w.Key("transport"), m.transport);
  w.Close();
}

void EncodeError(const Error& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"error\"";
  std::string& code = w.Key("code");
  code += '"';
  code += ToString(m.code);
  code += '"';
  AppendString(w.Key("message"), m.message);
  if (m.robot) AppendInt(w.Key("robot"), *m.robot);
  w.Key("fatal") += m.fatal ? "true" : "false";
  w.Close();
}

void EncodeDatagrams(const Datagrams& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"datagrams\"";
  std::string& items = w.Key("items");
  items += '[';
  for (std::size_t i = 0; i < m.items.size(); ++i) {
    if (i > 0) items += ',';
    detail::WriteDatagram(m.items[i], items);
  }
  items += ']';
  w.Close();
}

void EncodeEnd(const End& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"end\"";
  AppendString(w.Key("reason"), m.reason);
  AppendInt(w.Key("tick"), m.tick);
  w.Close();
}

void EncodeJoin(const Join& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"join\"";
  AppendString(w.Key("protocol"), m.protocol);
  AppendString(w.Key("name"), m.name);
  if (m.robots) AppendIntArray(w.Key("robots"), *m.robots);
  if (m.count) AppendInt(w.Key("count"), *m.count);
  if (!m.transport.empty()) AppendString(w.Key("transport"), m.transport);
  w.Close();
}

void EncodeDemand(const Demand& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"demand\"";
  AppendInt(w.Key("robot"), m.robot);
  AppendInt(w.Key("tick"), m.tick);
  AppendDouble(w.Key("speed_mps"), m.speed_mps);
  AppendDouble(w.Key("turn_rate_radps"), m.turn_rate_radps);
  if (m.crumbs) {
    std::string& s = w.Key("crumbs");
    s += '[';
    for (std::size_t i = 0; i < m.crumbs->size(); ++i) {
      if (i > 0) s += ',';
      detail::WriteDatagram((*m.crumbs)[i], s);
    }
    s += ']';
  }
  w.Close();
}

void EncodeFetch(const Fetch& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"fetch\"";
  detail::WriteDatagramIds(m.ids, w.Key("ids"));
  w.Close();
}

void EncodeReport(const Report& m, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"report\"";
  AppendInt(w.Key("robot"), m.robot);
  std::string& s = w.Key("values");
  ObjectWriter values(s);
  for (const auto& [name, value] : m.values) AppendDouble(values.EscapedKey(name), value);
  values.Close();
  w.Close();
}

// decoding helpers

std::vector<int> ReadRobotIds(const Json& value, const Path& path) {
  const Json& list = detail::ReadArray(value, path);
  std::vector<int> ids;
  ids.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) ids.push_back(detail::ReadRobotId(list[i], path.Index(i)));
  return ids;
}

std::vector<DatagramId> ReadDatagramIds(const Json& value, const Path& path) {
  const Json& list = detail::ReadArray(value, path);
  std::vector<DatagramId> ids;
  ids.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) ids.push_back(detail::ReadDatagramId(list[i], path.Index(i)));
  return ids;
}

// a datagram inside a TCP message: a wrong kind or version is a bad field of that message
CrumbDatagram ReadEmbeddedDatagram(const Json& value, const Path& path) {
  try {
    return detail::ReadDatagram(value, path);
  } catch (detail::Failure& failure) {
    if (failure.code == ErrorCode::kVersionMismatch || failure.code == ErrorCode::kUnknownType) {
      failure.code = ErrorCode::kBadField;
    }
    throw;
  }
}

Mode ReadMode(const Json& value, const Path& path) {
  const std::string& text = detail::ReadString(value, path);
  const std::optional<Mode> mode = FromString<Mode>(text);
  if (!mode) Fail(ErrorCode::kBadField, path, "expected \"lockstep\" or \"realtime\", got \"" + text + "\"");
  return *mode;
}

double ReadNonNegative(const Json& value, const Path& path) {
  const double d = detail::ReadDouble(value, path);
  if (!(d >= 0.0)) Fail(ErrorCode::kBadField, path, "must be >= 0");
  return d;
}

std::int64_t ReadTick(const Json& value, const Path& path) { return detail::ReadInt(value, path, 0, INT64_MAX); }

// the version goes first: a peer of another MAJOR may mean anything by its other fields
std::string ReadProtocol(const Json& o, const Path& path) {
  const Path field = path.Field("protocol");
  const std::string& text = detail::ReadString(Need(o, "protocol", path), field);
  const std::optional<Version> version = ParseVersion(text);
  if (!version) Fail(ErrorCode::kBadField, field, "expected \"MAJOR.MINOR\", got \"" + text + "\"");
  if (!IsCompatible(*version)) {
    Fail(ErrorCode::kVersionMismatch, field,
         "version " + text + " is not compatible with " + std::string(kVersion) + " (MAJOR differs)");
  }
  return text;
}

template <std::size_t N>
std::optional<std::array<double, N>> ReadOptionalDoubles(const Json& o, std::string_view key, const Path& path,
                                                         std::string_view what) {
  const Json* v = Find(o, key);
  if (v == nullptr) return std::nullopt;
  std::array<double, N> a;
  detail::ReadDoubles(*v, path.Field(key), a.data(), N, what);
  return a;
}

std::optional<double> ReadOptionalDouble(const Json& o, std::string_view key, const Path& path) {
  const Json* v = Find(o, key);
  if (v == nullptr) return std::nullopt;
  return detail::ReadDouble(*v, path.Field(key));
}

Hello DecodeHello(const Json& o, const Path& p) {
  Hello m;
  m.protocol = ReadProtocol(o, p);
  m.server = detail::ReadString(Need(o, "server", p), p.Field("server"));
  {
    const Path cp = p.Field("capabilities");
    const Json& caps = detail::ReadArray(Need(o, "capabilities", p), cp);
    for (std::size_t i = 0; i < caps.size(); ++i) m.capabilities.push_back(detail::ReadString(caps[i], cp.Index(i)));
  }
  m.mode = ReadMode(Need(o, "mode", p), p.Field("mode"));
  m.tick_s = detail::ReadDouble(Need(o, "tick_s", p), p.Field("tick_s"));
  if (!(m.tick_s > 0.0)) Fail(ErrorCode::kBadField, p.Field("tick_s"), "must be > 0");
  m.robots = static_cast<int>(detail::ReadInt(Need(o, "robots", p), p.Field("robots"), 0, INT_MAX));
  m.free_robots = ReadRobotIds(Need(o, "free_robots", p), p.Field("free_robots"));
  m.crumb_port = static_cast<int>(detail::ReadInt(Need(o, "crumb_port", p), p.Field("crumb_port"), 0, 65535));
  m.crumb_address = detail::ReadString(Need(o, "crumb_address", p), p.Field("crumb_address"));
  m.run = detail::ReadString(Need(o, "run", p), p.Field("run"));
  m.max_line_bytes = detail::ReadInt(Need(o, "max_line_bytes", p), p.Field("max_line_bytes"), 1, INT64_MAX);
  return m;
}

// join's and welcome's optional transport: "shm", or "socket" (the default, read as "")
std::string ReadTransport(const Json& o, const Path& p) {
  const Json* v = Find(o, "transport");
  if (v == nullptr) return "";
  std::string t = detail::ReadString(*v, p.Field("transport"));
  if (t != "shm" && t != "socket") Fail(ErrorCode::kBadField, p.Field("transport"), "expected \"shm\" or \"socket\"");
  return t == "shm" ? t : "";
}

Welcome DecodeWelcome(const Json& o, const Path& p) {
  Welcome m;
  m.robots = ReadRobotIds(Need(o, "robots", p), p.Field("robots"));
  m.mode = ReadMode(Need(o, "mode", p), p.Field("mode"));
  m.tick = ReadTick(Need(o, "tick", p), p.Field("tick"));
  m.run = detail::ReadString(Need(o, "run", p), p.Field("run"));
  m.deadline_s = ReadNonNegative(Need(o, "deadline_s", p), p.Field("deadline_s"));
  if (const Json* key = Find(o, "crumb_key")) {
    m.crumb_key = detail::ReadString(*key, p.Field("crumb_key"));
    if (!IsCrumbKey(m.crumb_key)) detail::Fail(ErrorCode::kBadField, p.Field("crumb_key"), "expected 64 hex digits");
  }
  m.transport = ReadTransport(o, p);
  return m;
}

Sensor DecodeSensor(const Json& o, const Path& p) {
  Sensor m;
  m.robot = detail::ReadRobotId(Need(o, "robot", p), p.Field("robot"));
  m.tick = ReadTick(Need(o, "tick", p), p.Field("tick"));
  m.time_s = ReadNonNegative(Need(o, "time_s", p), p.Field("time_s"));

  // optional readings
  m.position_m = ReadOptionalDoubles<2>(o, "position_m", p, "numbers [x, y]");
  m.heading_rad = ReadOptionalDouble(o, "heading_rad", p);
  m.speed_mps = ReadOptionalDouble(o, "speed_mps", p);
  m.turn_rate_radps = ReadOptionalDouble(o, "turn_rate_radps", p);
  m.sonar_m = ReadOptionalDoubles<kSonarBeams>(o, "sonar_m", p, "numbers");
  m.laser_m = ReadOptionalDoubles<kLaserBeams>(o, "laser_m", p, "numbers");
  if (const Json* v = Find(o, "regions")) {
    const Path rp = p.Field("regions");
    if (!v->is_array()) detail::FailType(rp, "an array of " + std::to_string(kRegionCount) + " booleans", *v);
    if (v->size() != kRegionCount) {
      Fail(ErrorCode::kBadField, rp,
           "expected " + std::to_string(kRegionCount) + " booleans, got " + std::to_string(v->size()));
    }
    std::array<bool, kRegionCount> regions{};
    for (std::size_t i = 0; i < kRegionCount; ++i) regions[i] = detail::ReadBool((*v)[i], rp.Index(i));
    m.regions = regions;
  }
  m.home_bearing_rad = ReadOptionalDouble(o, "home_bearing_rad", p);
  m.goal_bearing_rad = ReadOptionalDouble(o, "goal_bearing_rad", p);

  // task state, always present
  m.loaded = detail::ReadBool(Need(o, "loaded", p), p.Field("loaded"));
  m.stalled = detail::ReadBool(Need(o, "stalled", p), p.Field("stalled"));
  m.deliveries = static_cast<int>(detail::ReadInt(Need(o, "deliveries", p), p.Field("deliveries"), 0, INT_MAX));
  if (const Json* v = Find(o, "failed"); v && !v->is_null()) m.failed = detail::ReadBool(*v, p.Field("failed"));

  // lockstep crumb announcements
  if (const Json* v = Find(o, "crumbs_due")) m.crumbs_due = ReadDatagramIds(*v, p.Field("crumbs_due"));
  return m;
}

Error DecodeErrorMessage(const Json& o, const Path& p) {
  Error m;
  const std::string& code = detail::ReadString(Need(o, "code", p), p.Field("code"));
  // a code from a newer server is still an error: it reads as internal
  m.code = FromString<ErrorCode>(code).value_or(ErrorCode::kInternal);
  m.message = detail::ReadString(Need(o, "message", p), p.Field("message"));
  if (const Json* v = Find(o, "robot")) m.robot = detail::ReadRobotId(*v, p.Field("robot"));
  m.fatal = detail::ReadBool(Need(o, "fatal", p), p.Field("fatal"));
  return m;
}

Datagrams DecodeDatagrams(const Json& o, const Path& p) {
  Datagrams m;
  const Path ip = p.Field("items");
  const Json& items = detail::ReadArray(Need(o, "items", p), ip);
  m.items.reserve(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) m.items.push_back(ReadEmbeddedDatagram(items[i], ip.Index(i)));
  return m;
}

End DecodeEnd(const Json& o, const Path& p) {
  End m;
  m.reason = detail::ReadString(Need(o, "reason", p), p.Field("reason"));
  m.tick = ReadTick(Need(o, "tick", p), p.Field("tick"));
  return m;
}

Join DecodeJoin(const Json& o, const Path& p) {
  Join m;
  m.protocol = ReadProtocol(o, p);
  if (const Json* v = Find(o, "name")) m.name = detail::ReadString(*v, p.Field("name"));
  const Json* robots = Find(o, "robots");
  const Json* count = Find(o, "count");
  if (robots != nullptr && count != nullptr) Fail(ErrorCode::kBadField, p, "give either robots or count, not both");
  if (robots == nullptr && count == nullptr) Fail(ErrorCode::kMissingField, p, "missing field robots (or count)");
  if (robots != nullptr) {
    const Path rp = p.Field("robots");
    std::vector<int> ids = ReadRobotIds(*robots, rp);
    if (ids.empty()) Fail(ErrorCode::kBadField, rp, "must name at least one robot");
    std::set<int> seen;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (!seen.insert(ids[i]).second) {
        Fail(ErrorCode::kBadField, rp.Index(i), "robot " + std::to_string(ids[i]) + " is listed twice");
      }
    }
    m.robots = std::move(ids);
  } else {
    m.count = static_cast<int>(detail::ReadInt(*count, p.Field("count"), 1, INT_MAX));
  }
  m.transport = ReadTransport(o, p);
  return m;
}

Demand DecodeDemand(const Json& o, const Path& p) {
  Demand m;
  m.robot = detail::ReadRobotId(Need(o, "robot", p), p.Field("robot"));
  m.tick = ReadTick(Need(o, "tick", p), p.Field("tick"));
  m.speed_mps = detail::ReadDouble(Need(o, "speed_mps", p), p.Field("speed_mps"));
  m.turn_rate_radps = detail::ReadDouble(Need(o, "turn_rate_radps", p), p.Field("turn_rate_radps"));
  if (const Json* v = Find(o, "crumbs")) {
    const Path cp = p.Field("crumbs");
    const Json& list = detail::ReadArray(*v, cp);
    std::vector<CrumbDatagram> crumbs;
    crumbs.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      CrumbDatagram d = ReadEmbeddedDatagram(list[i], cp.Index(i));
      if (d.sender != m.robot) {
        Fail(ErrorCode::kBadField, cp.Index(i).Field("sender"),
             "must equal demand.robot (" + std::to_string(m.robot) + "), got " + std::to_string(d.sender));
      }
      crumbs.push_back(std::move(d));
    }
    m.crumbs = std::move(crumbs);
  }
  return m;
}

Fetch DecodeFetch(const Json& o, const Path& p) {
  Fetch m;
  m.ids = ReadDatagramIds(Need(o, "ids", p), p.Field("ids"));
  return m;
}

Report DecodeReport(const Json& o, const Path& p) {
  Report m;
  m.robot = detail::ReadRobotId(Need(o, "robot", p), p.Field("robot"));
  const Path vp = p.Field("values");
  const Json& values = detail::ReadObject(Need(o, "values", p), vp);
  for (const auto& [name, value] : values.items()) m.values[name] = detail::ReadDouble(value, vp.Field(name));
  return m;
}

// simdjson reads "-0" as the integer 0: the fast path reads "-0.0" instead, so that a speed keeps
// its sign (a "-0" inside a string changes too, which no field of a flat demand can show)
std::string_view MinusZeroAsDouble(std::string_view text, std::string& copy) {
  std::size_t from = 0;
  for (std::size_t i = text.find("-0"); i != std::string_view::npos; i = text.find("-0", i + 2)) {
    const char next = i + 2 < text.size() ? text[i + 2] : ' ';
    if (next == '.' || next == 'e' || next == 'E' || (next >= '0' && next <= '9')) continue;
    copy.append(text.substr(from, i + 2 - from));
    copy += ".0";
    from = i + 2;
  }
  if (from == 0) return text;
  copy.append(text.substr(from));
  return copy;
}

// the demand fast path: the fields of a flat demand read straight from simdjson's tree, without
// copying it into nlohmann's; anything else returns false and the general decoder decides
bool FastDecodeDemand(std::string_view text, Demand& out) {
  enum : unsigned { kType = 1, kRobot = 2, kTick = 4, kSpeed = 8, kTurn = 16, kAll = 31 };
  std::string copy;
  text = MinusZeroAsDouble(text, copy);
  simdjson::dom::element root;
  simdjson::dom::object object;
  if (!detail::FastParse(text, root) || root.get_object().get(object) != simdjson::SUCCESS) return false;
  unsigned seen = 0;
  for (const simdjson::dom::key_value_pair member : object) {
    const std::string_view key = member.key;
    unsigned bit = 0;
    if (key == "type")
      bit = kType;
    else if (key == "robot")
      bit = kRobot;
    else if (key == "tick")
      bit = kTick;
    else if (key == "speed_mps")
      bit = kSpeed;
    else if (key == "turn_rate_radps")
      bit = kTurn;
    // crumbs, even null ones, and nested values are for the general decoder; other unknown fields are ignored
    else if (key == "crumbs" || member.value.is<simdjson::dom::array>() || member.value.is<simdjson::dom::object>())
      return false;
    else
      continue;
    // a repeated field: the general decoder takes the last one
    if ((seen & bit) != 0) return false;
    seen |= bit;
    const simdjson::dom::element value = member.value;
    std::string_view type;
    std::int64_t integer = 0;
    double number = 0.0;
    switch (bit) {
      case kType:
        if (value.get_string().get(type) != simdjson::SUCCESS || type != "demand") return false;
        break;
      case kRobot:
        if (value.get_int64().get(integer) != simdjson::SUCCESS || integer < 0 || integer > INT_MAX) return false;
        out.robot = static_cast<int>(integer);
        break;
      case kTick:
        if (value.get_int64().get(out.tick) != simdjson::SUCCESS || out.tick < 0) return false;
        break;
      default:
        if (!value.is_number() || value.get_double().get(number) != simdjson::SUCCESS) return false;
        (bit == kSpeed ? out.speed_mps : out.turn_rate_radps) = number;
    }
  }
  return seen == kAll;
}

// the sensor fast path (what every controller reads every tick): the fields read straight from
// simdjson's tree, without copying it into nlohmann's. It takes only what the general decoder
// reads the same way (integers as integers, no repeated field, every check passed); anything
// else returns false and the general decoder decides.
bool FastNumber(simdjson::dom::element value, double& out) {
  return value.is_number() && value.get_double().get(out) == simdjson::SUCCESS && std::isfinite(out);
}

bool FastInteger(simdjson::dom::element value, std::int64_t max, std::int64_t& out) {
  return value.get_int64().get(out) == simdjson::SUCCESS && out >= 0 && out <= max;
}

template <std::size_t N>
bool FastNumbers(simdjson::dom::element value, std::optional<std::array<double, N>>& out) {
  simdjson::dom::array array;
  if (value.get_array().get(array) != simdjson::SUCCESS || array.size() != N) return false;
  std::array<double, N> numbers;
  std::size_t i = 0;
  for (const simdjson::dom::element item : array)
    if (!FastNumber(item, numbers[i++])) return false;
  out = numbers;
  return true;
}

bool FastOptionalNumber(simdjson::dom::element value, std::optional<double>& out) {
  double number = 0.0;
  if (!FastNumber(value, number)) return false;
  out = number;
  return true;
}

bool FastInt(simdjson::dom::element value, int& out) {
  std::int64_t integer = 0;
  if (!FastInteger(value, INT_MAX, integer)) return false;
  out = static_cast<int>(integer);
  return true;
}

bool FastBool(simdjson::dom::element value, bool& out) { return value.get_bool().get(out) == simdjson::SUCCESS; }

bool FastRegions(simdjson::dom::element value, std::optional<std::array<bool, kRegionCount>>& out) {
  simdjson::dom::array array;
  if (value.get_array().get(array) != simdjson::SUCCESS || array.size() != kRegionCount) return false;
  std::array<bool, kRegionCount> regions{};
  std::size_t i = 0;
  for (const simdjson::dom::element item : array)
    if (!FastBool(item, regions[i++])) return false;
  out = regions;
  return true;
}

bool FastDatagramIds(simdjson::dom::element value, std::optional<std::vector<DatagramId>>& out) {
  simdjson::dom::array list;
  if (value.get_array().get(list) != simdjson::SUCCESS) return false;
  std::vector<DatagramId> ids;
  ids.reserve(list.size());
  for (const simdjson::dom::element item : list) {
    simdjson::dom::array pair;
    std::int64_t sender = 0, seq = 0;
    if (item.get_array().get(pair) != simdjson::SUCCESS || pair.size() != 2 ||
        !FastInteger(pair.at(0).value_unsafe(), INT_MAX, sender) ||
        !FastInteger(pair.at(1).value_unsafe(), UINT32_MAX, seq))
      return false;
    ids.push_back({static_cast<int>(sender), static_cast<std::uint32_t>(seq)});
  }
  out = std::move(ids);
  return true;
}

bool FastDecodeSensor(std::string_view text, Sensor& out) {
  simdjson::dom::element root;
  simdjson::dom::object object;
  if (!detail::FastParse(text, root) || root.get_object().get(object) != simdjson::SUCCESS) return false;
  enum Field : unsigned {
    kType,
    kRobot,
    kTick,
    kTime,
    kPosition,
    kHeading,
    kSpeed,
    kTurnRate,
    kSonar,
    kLaser,
    kRegions,
    kHomeBearing,
    kGoalBearing,
    kLoaded,
    kStalled,
    kDeliveries,
    kFailed,
    kCrumbsDue,
    kFields
  };
  static constexpr std::string_view kKeys[kFields] = {"type",
                                                      "robot",
                                                      "tick",
                                                      "time_s",
                                                      "position_m",
                                                      "heading_rad",
                                                      "speed_mps",
                                                      "turn_rate_radps",
                                                      "sonar_m",
                                                      "laser_m",
                                                      "regions",
                                                      "home_bearing_rad",
                                                      "goal_bearing_rad",
                                                      "loaded",
                                                      "stalled",
                                                      "deliveries",
                                                      "failed",
                                                      "crumbs_due"};
  constexpr std::uint32_t kRequired =
      1u << kType | 1u << kRobot | 1u << kTick | 1u << kTime | 1u << kLoaded | 1u << kStalled | 1u << kDeliveries;
  std::uint32_t seen = 0;
  for (const simdjson::dom::key_value_pair member : object) {
    const auto found = std::ranges::find(kKeys, member.key);
    if (found == std::end(kKeys)) continue;  // unknown fields are ignored, as the general decoder does
    const auto field = static_cast<Field>(found - std::begin(kKeys));
    if ((seen & (1u << field)) != 0) return false;  // repeated: the general decoder takes the last one
    seen |= 1u << field;
    const simdjson::dom::element value = member.value;
    if (value.is_null()) {
      // an optional field's null reads as its absence; a required one's is an error
      if ((kRequired & (1u << field)) != 0) return false;
      continue;
    }
    bool ok = false;
    switch (field) {
      case kType: {
        std::string_view type;
        ok = value.get_string().get(type) == simdjson::SUCCESS && type == "sensor";
        break;
      }
      case kRobot:
        ok = FastInt(value, out.robot);
        break;
      case kTick:
        ok = FastInteger(value, INT64_MAX, out.tick);
        break;
      case kTime:
        ok = FastNumber(value, out.time_s) && out.time_s >= 0.0;
        break;
      case kPosition:
        ok = FastNumbers(value, out.position_m);
        break;
      case kHeading:
        ok = FastOptionalNumber(value, out.heading_rad);
        break;
      case kSpeed:
        ok = FastOptionalNumber(value, out.speed_mps);
        break;
      case kTurnRate:
        ok = FastOptionalNumber(value, out.turn_rate_radps);
        break;
      case kSonar:
        ok = FastNumbers(value, out.sonar_m);
        break;
      case kLaser:
        ok = FastNumbers(value, out.laser_m);
        break;
      case kRegions:
        ok = FastRegions(value, out.regions);
        break;
      case kHomeBearing:
        ok = FastOptionalNumber(value, out.home_bearing_rad);
        break;
      case kGoalBearing:
        ok = FastOptionalNumber(value, out.goal_bearing_rad);
        break;
      case kLoaded:
        ok = FastBool(value, out.loaded);
        break;
      case kStalled:
        ok = FastBool(value, out.stalled);
        break;
      case kDeliveries:
        ok = FastInt(value, out.deliveries);
        break;
      case kFailed:
        ok = FastBool(value, out.failed);
        break;
      case kCrumbsDue:
        ok = FastDatagramIds(value, out.crumbs_due);
        break;
      case kFields:
        break;
    }
    if (!ok) return false;
  }
  return (seen & kRequired) == kRequired;
}

// shared front half of both decoders: length, JSON, object, type
struct Parsed {
  Json tree;
  std::string type;
};

std::optional<DecodeError> ParseLine(std::string_view line, Parsed& parsed) {
  if (line.size() > kMaxLineBytes) {
    return DecodeError{ErrorCode::kLineTooLong, "line: " + std::to_string(line.size()) + " bytes, the limit is " +
                                                    std::to_string(kMaxLineBytes)};
  }
  if (auto error = detail::ParseJson(line, parsed.tree)) return detail::ToDecodeError(*error, error->root_type);
  if (!parsed.tree.is_object()) {
    return DecodeError{ErrorCode::kMalformedJson,
                       std::string("expected a JSON object, got ") + parsed.tree.type_name()};
  }
  const auto it = parsed.tree.find("type");
  if (it == parsed.tree.end()) return DecodeError{ErrorCode::kMissingField, "type: missing field"};
  if (!it->is_string()) {
    return DecodeError{ErrorCode::kBadField, std::string("type: expected a string, got ") + it->type_name()};
  }
  parsed.type = it->get<std::string>();
  return std::nullopt;
}

std::string_view StripTerminator(std::string_view line) {
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

DecodeError UnknownType(std::string_view side, const std::string& type) {
  std::string message = "type: unknown ";
  message += side;
  message += " message type ";
  AppendString(message, type);
  return DecodeError{ErrorCode::kUnknownType, std::move(message)};
}

}  // namespace

std::string_view ToString(ErrorCode code) {
  const auto i = static_cast<std::size_t>(code);
  return i < std::size(kErrorCodeNames) ? kErrorCodeNames[i] : std::string_view("internal");
}

template <>
std::optional<ErrorCode> FromString<ErrorCode>(std::string_view text) {
  for (std::size_t i = 0; i < std::size(kErrorCodeNames); ++i) {
    if (kErrorCodeNames[i] == text) return static_cast<ErrorCode>(i);
  }
  return std::nullopt;
}

std::string_view ToString(Mode mode) { return mode == Mode::kRealtime ? "realtime" : "lockstep"; }

template <>
std::optional<Mode> FromString<Mode>(std::string_view text) {
  if (text == "lockstep") return Mode::kLockstep;
  if (text == "realtime") return Mode::kRealtime;
  return std::nullopt;
}

std::optional<Version> ParseVersion(std::string_view text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  auto number = [](std::string_view digits, int& out) {
    if (digits.empty() || digits.size() > 9) return false;
    for (const char c : digits) {
      if (c < '0' || c > '9') return false;
    }
    std::from_chars(digits.data(), digits.data() + digits.size(), out);
    return true;
  };
  Version v;
  if (!number(text.substr(0, dot), v.major) || !number(text.substr(dot + 1), v.minor)) return std::nullopt;
  return v;
}

void EncodeSensor(const Sensor& m, std::string& out) {
  // a laser scan is ~361 x 18 bytes; reserve once instead of growing
  out.reserve(out.size() + (m.laser_m ? 7168 : 512));
  ObjectWriter w(out);
  w.Key("type") += "\"sensor\"";
  AppendInt(w.Key("robot"), m.robot);
  AppendInt(w.Key("tick"), m.tick);
  AppendDouble(w.Key("time_s"), m.time_s);
  if (m.position_m) AppendDoubleArray(w.Key("position_m"), m.position_m->data(), 2);
  if (m.heading_rad) AppendDouble(w.Key("heading_rad"), *m.heading_rad);
  if (m.speed_mps) AppendDouble(w.Key("speed_mps"), *m.speed_mps);
  if (m.turn_rate_radps) AppendDouble(w.Key("turn_rate_radps"), *m.turn_rate_radps);
  if (m.sonar_m) AppendDoubleArray(w.Key("sonar_m"), m.sonar_m->data(), kSonarBeams);
  if (m.laser_m) AppendDoubleArray(w.Key("laser_m"), m.laser_m->data(), kLaserBeams);
  if (m.regions) {
    std::string& s = w.Key("regions");
    s += '[';
    for (std::size_t i = 0; i < kRegionCount; ++i) {
      if (i > 0) s += ',';
      s += (*m.regions)[i] ? "true" : "false";
    }
    s += ']';
  }
  if (m.home_bearing_rad) AppendDouble(w.Key("home_bearing_rad"), *m.home_bearing_rad);
  if (m.goal_bearing_rad) AppendDouble(w.Key("goal_bearing_rad"), *m.goal_bearing_rad);
  w.Key("loaded") += m.loaded ? "true" : "false";
  w.Key("stalled") += m.stalled ? "true" : "false";
  AppendInt(w.Key("deliveries"), m.deliveries);
  if (m.failed) w.Key("failed") += "true";
  if (m.crumbs_due) detail::WriteDatagramIds(*m.crumbs_due, w.Key("crumbs_due"));
  w.Close();
  out += '\n';
}

void EncodeTo(const ServerMessage& message, std::string& out) {
  std::visit(Overloaded{
                 [&](const Hello& m) { EncodeHello(m, out); },
                 [&](const Welcome& m) { EncodeWelcome(m, out); },
                 [&](const Sensor& m) { EncodeSensor(m, out); },
                 [&](const Error& m) { EncodeError(m, out); },
                 [&](const Datagrams& m) { EncodeDatagrams(m, out); },
                 [&](const End& m) { EncodeEnd(m, out); },
             },
             message);
  // EncodeSensor ends its own line
  if (!std::holds_alternative<Sensor>(message)) out += '\n';
}

void EncodeTo(const ClientMessage& message, std::string& out) {
  std::visit(Overloaded{
                 [&](const Join& m) { EncodeJoin(m, out); },
                 [&](const Demand& m) { EncodeDemand(m, out); },
                 [&](const Fetch& m) { EncodeFetch(m, out); },
                 [&](const Report& m) { EncodeReport(m, out); },
                 [&](const Bye&) { out += "{\"type\":\"bye\"}"; },
             },
             message);
  out += '\n';
}

std::string_view MessageType(const ServerMessage& message) {
  static constexpr std::string_view kNames[] = {"hello", "welcome", "sensor", "error", "datagrams", "end"};
  static_assert(std::size(kNames) == std::variant_size_v<ServerMessage>);
  return kNames[message.index()];
}

std::string_view MessageType(const ClientMessage& message) {
  static constexpr std::string_view kNames[] = {"join", "demand", "fetch", "report", "bye"};
  static_assert(std::size(kNames) == std::variant_size_v<ClientMessage>);
  return kNames[message.index()];
}

std::string Encode(const ServerMessage& message) {
  std::string out;
  EncodeTo(message, out);
  return out;
}

std::string Encode(const ClientMessage& message) {
  std::string out;
  EncodeTo(message, out);
  return out;
}

namespace {

DecodeResult<ClientMessage> DecodeClientGeneral(std::string_view line) {
  try {
    Parsed parsed;
    if (auto error = ParseLine(line, parsed)) return *std::move(error);
    const Json& o = parsed.tree;
    const Path root{nullptr, parsed.type, 0, false};
    if (parsed.type == "demand") return ClientMessage{DecodeDemand(o, root)};
    if (parsed.type == "join") return ClientMessage{DecodeJoin(o, root)};
    if (parsed.type == "fetch") return ClientMessage{DecodeFetch(o, root)};
    if (parsed.type == "report") return ClientMessage{DecodeReport(o, root)};
    if (parsed.type == "bye") return ClientMessage{Bye{}};
    return UnknownType("client", parsed.type);
  } catch (detail::Failure& failure) {
    return DecodeError{failure.code, std::move(failure.message)};
  } catch (const std::exception& e) {
    return DecodeError{ErrorCode::kInternal, std::string("decoder failed: ") + e.what()};
  }
}

}  // namespace

DecodeResult<ClientMessage> DecodeClient(std::string_view line) {
  line = StripTerminator(line);
  // the common case, one flat demand, skips the tree
  if (line.size() <= kMaxLineBytes) {
    Demand demand;
    if (FastDecodeDemand(line, demand)) return ClientMessage{std::move(demand)};
  }
  return DecodeClientGeneral(line);
}

namespace {

DecodeResult<ServerMessage> DecodeServerGeneral(std::string_view line) {
  try {
    Parsed parsed;
    if (auto error = ParseLine(line, parsed)) return *std::move(error);
    const Json& o = parsed.tree;
    const Path root{nullptr, parsed.type, 0, false};
    if (parsed.type == "sensor") return ServerMessage{DecodeSensor(o, root)};
    if (parsed.type == "hello") return ServerMessage{DecodeHello(o, root)};
    if (parsed.type == "welcome") return ServerMessage{DecodeWelcome(o, root)};
    if (parsed.type == "error") return ServerMessage{DecodeErrorMessage(o, root)};
    if (parsed.type == "datagrams") return ServerMessage{DecodeDatagrams(o, root)};
    if (parsed.type == "end") return ServerMessage{DecodeEnd(o, root)};
    return UnknownType("server", parsed.type);
  } catch (detail::Failure& failure) {
    return DecodeError{failure.code, std::move(failure.message)};
  } catch (const std::exception& e) {
    return DecodeError{ErrorCode::kInternal, std::string("decoder failed: ") + e.what()};
  }
}

}  // namespace

DecodeResult<ServerMessage> DecodeServer(std::string_view line) {
  line = StripTerminator(line);
  // the common case, a sensor message, skips the tree
  if (line.size() <= kMaxLineBytes) {
    Sensor sensor;
    if (FastDecodeSensor(line, sensor)) return ServerMessage{std::move(sensor)};
  }
  return DecodeServerGeneral(line);
}

namespace detail {

bool FastDecodeSensorForTest(std::string_view line, Sensor& out) { return FastDecodeSensor(line, out); }

DecodeResult<ServerMessage> DecodeServerGeneralForTest(std::string_view line) {
  return DecodeServerGeneral(StripTerminator(line));
}

bool FastDecodeDemandForTest(std::string_view line, Demand& out) { return FastDecodeDemand(line, out); }

DecodeResult<ClientMessage> DecodeClientGeneralForTest(std::string_view line) {
  return DecodeClientGeneral(StripTerminator(line));
}

}  // namespace detail

}  // namespace arena::protocol
