#include "json.h"

#include <simdjson.h>

#include <charconv>
#include <climits>
#include <cmath>
#include <system_error>
#include <utility>
#include <vector>

namespace arena::protocol::detail {

namespace {

// builds the tree as nlohmann's own DOM parser does, with three rules of the protocol on top:
// nesting is bounded, "-0" stays a negative zero, and an overflowing number says where it was
class TreeBuilder {
 public:
  TreeBuilder(Json& root, std::size_t size) : root_(root), size_(size) {}

  bool null() { return Put(Json(nullptr)); }
  bool boolean(bool b) { return Put(Json(b)); }
  // nlohmann reads only tokens with a '-' as signed integers, so a signed 0 was "-0"
  bool number_integer(std::int64_t v) { return v == 0 ? Put(Json(-0.0)) : Put(Json(v)); }
  bool number_unsigned(std::uint64_t v) { return Put(Json(v)); }
  bool number_float(double v, const std::string&) { return Put(Json(v)); }
  bool string(std::string& s) {
    if (stack_.size() == 1 && stack_.back().key == "type") type_ = s;
    return Put(Json(std::move(s)));
  }
  bool binary(Json::binary_t&) { return false; }
  bool start_object(std::size_t) { return Open(Json::object()); }
  bool start_array(std::size_t) { return Open(Json::array()); }
  bool key(std::string& k) {
    stack_.back().key = k;
    return true;
  }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }

  bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::detail::exception& e) {
    // the position counts the bytes read, the offending one included
    error_.byte = position > 0 ? position - 1 : 0;
    error_.root_type = type_;
    if (e.id == 406) {
      error_.overflow_path = Where();
      error_.what = "number is not finite";
    } else if (done_) {
      error_.what = "unexpected bytes after the JSON value";
    } else if (*error_.byte >= size_) {
      if (last_token.starts_with('"')) {
        error_.what = "unterminated string";
      } else if (stack_.empty()) {
        error_.what = size_ == 0 ? "empty line" : "no JSON value";
      } else {
        error_.what = stack_.back().node->is_array() ? "unterminated array" : "unterminated object";
      }
    } else {
      // "[json.exception.parse_error.101] parse error at line 1, column 8: syntax error ..."
      const std::string_view text = e.what();
      const std::size_t column = text.find("column ");
      const std::size_t colon = column == std::string_view::npos ? column : text.find(": ", column);
      error_.what = colon == std::string_view::npos ? std::string(text) : std::string(text.substr(colon + 2));
    }
    return false;
  }

  ParseError& error() { return error_; }

 private:
  struct Frame {
    Json* node;
    std::string key;
  };

  Json* Slot() {
    if (stack_.empty()) {
      done_ = true;
      return &root_;
    }
    Frame& top = stack_.back();
    if (top.node->is_array()) {
      top.node->push_back(nullptr);
      return &top.node->back();
    }
    // a repeated key: the last one wins
    return &(*top.node)[top.key];
  }

  bool Put(Json&& value) {
    *Slot() = std::move(value);
    return true;
  }

  bool Open(Json&& container) {
    if (stack_.size() >= static_cast<std::size_t>(kMaxDepth)) {
      error_.what = "nesting deeper than " + std::to_string(kMaxDepth);
      error_.root_type = type_;
      return false;
    }
    Json* slot = Slot();
    *slot = std::move(container);
    done_ = false;
    stack_.push_back(Frame{slot, {}});
    return true;
  }

  bool Close() {
    stack_.pop_back();
    done_ = stack_.empty();
    return true;
  }

  // the path of the value being read, e.g. "crumbs[0].crumbs[2][3]"
  std::string Where() const {
    std::string s;
    for (const Frame& f : stack_) {
      if (f.node->is_array()) {
        // an open container is the last element of its array; the failing value is not stored yet
        const bool innermost = &f == &stack_.back();
        s += '[';
        AppendUint(s, innermost ? f.node->size() : f.node->size() - 1);
        s += ']';
      } else {
        if (!s.empty()) s += '.';
        s += f.key;
      }
    }
    return s;
  }

  Json& root_;
  std::size_t size_;
  std::vector<Frame> stack_;
  std::string type_;
  bool done_ = false;
  ParseError error_;
};

std::string_view TypeName(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "boolean";
    case Json::value_t::string:
      return "string";
    case Json::value_t::array:
      return "array";
    case Json::value_t::object:
      return "object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "number";
    default:
      return "something else";
  }
}

std::string NumberText(const Json& value) {
  std::string s;
  if (value.is_number_unsigned()) {
    AppendUint(s, value.get<std::uint64_t>());
  } else if (value.is_number_integer()) {
    AppendInt(s, value.get<std::int64_t>());
  } else {
    const double d = value.get<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    AppendDouble(s, d);
  }
  return s;
}

// simdjson's tree copied into nlohmann's, for the typed readers; simdjson bounds the depth
Json ToTree(simdjson::dom::element e) {
  switch (e.type()) {
    case simdjson::dom::element_type::ARRAY: {
      Json array = Json::array();
      auto& items = array.get_ref<Json::array_t&>();
      const simdjson::dom::array a = e.get_array().value_unsafe();
      items.reserve(a.size());
      for (const simdjson::dom::element item : a) items.push_back(ToTree(item));
      return array;
    }
    case simdjson::dom::element_type::OBJECT: {
      Json object = Json::object();
      // a repeated key: the last one wins
      const simdjson::dom::object o = e.get_object().value_unsafe();
      for (const simdjson::dom::key_value_pair member : o) {
        object[std::string(member.key)] = ToTree(member.value);
      }
      return object;
    }
    case simdjson::dom::element_type::INT64: {
      // non-negative integers are unsigned, as nlohmann reads them
      const std::int64_t v = e.get_int64().value_unsafe();
      return v >= 0 ? Json(static_cast<std::uint64_t>(v)) : Json(v);
    }
    case simdjson::dom::element_type::UINT64:
      return Json(e.get_uint64().value_unsafe());
    case simdjson::dom::element_type::DOUBLE:
      return Json(e.get_double().value_unsafe());
    case simdjson::dom::element_type::STRING:
      return Json(std::string(e.get_string().value_unsafe()));
    case simdjson::dom::element_type::BOOL:
      return Json(e.get_bool().value_unsafe());
    case simdjson::dom::element_type::NULL_VALUE:
      break;
  }
  return Json(nullptr);
}

// simdjson reads "-0" as the integer 0; nlohmann's reader keeps the sign (a "-0" inside a string only
// costs time). An exponent's "e-0…" is not one: every number below 1e-4 is written with one.
bool HasMinusZero(std::string_view text) {
  for (std::size_t i = text.find("-0"); i != std::string_view::npos; i = text.find("-0", i + 2)) {
    const char before = i > 0 ? text[i - 1] : ' ';
    const char next = i + 2 < text.size() ? text[i + 2] : ' ';
    if (before != 'e' && before != 'E' && next != '.' && next != 'e' && next != 'E') return true;
  }
  return false;
}

std::optional<ParseError> ParseNlohmann(std::string_view text, Json& out) {
  TreeBuilder builder(out, text.size());
  if (Json::sax_parse(text.begin(), text.end(), &builder)) return std::nullopt;
  return std::move(builder.error());
}

}  // namespace

bool FastParse(std::string_view text, simdjson::dom::element& root) {
  thread_local simdjson::dom::parser parser;
  thread_local const bool ready = parser.allocate(kMaxLineBytes, kMaxDepth) == simdjson::SUCCESS;
  return ready && text.size() <= kMaxLineBytes && !HasMinusZero(text) &&
         parser.parse(text.data(), text.size()).get(root) == simdjson::SUCCESS;
}

std::optional<ParseError> ParseJson(std::string_view text, Json& out) {
  // simdjson takes what is valid; what it refuses, nlohmann decides and explains
  simdjson::dom::element root;
  if (FastParse(text, root)) {
    out = ToTree(root);
    return std::nullopt;
  }
  return ParseNlohmann(text, out);
}

DecodeError ToDecodeError(const ParseError& error, std::string_view root, std::string_view prefix) {
  if (error.overflow_path) {
    std::string where(root);
    if (!where.empty() && !error.overflow_path->empty() && error.overflow_path->front() != '[') where += '.';
    where += *error.overflow_path;
    return DecodeError{ErrorCode::kBadField, where + ": " + error.what};
  }
  std::string message(prefix);
  message += "malformed JSON";
  if (error.byte) message += " at byte " + std::to_string(*error.byte);
  message += ": " + error.what;
  return DecodeError{ErrorCode::kMalformedJson, std::move(message)};
}

void AppendString(std::string& out, std::string_view s) {
  out += Json(std::string(s)).dump(-1, ' ', false, Json::error_handler_t::replace);
}

void AppendDouble(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  if (value == 0.0 && std::signbit(value)) {
    out += "-0.0";
    return;
  }
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? static_cast<std::size_t>(ptr - buf) : 0);
}

void AppendInt(std::string& out, std::int64_t value) {
  char buf[24];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? static_cast<std::size_t>(ptr - buf) : 0);
}

void AppendUint(std::string& out, std::uint64_t value) {
  char buf[24];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? static_cast<std::size_t>(ptr - buf) : 0);
}

std::string Path::Render() const {
  // collect the chain root first
  std::vector<const Path*> chain;
  for (const Path* p = this; p != nullptr; p = p->parent) chain.push_back(p);
  std::string s;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const Path& p = **it;
    if (p.is_index) {
      s += '[';
      AppendUint(s, p.index);
      s += ']';
    } else {
      if (!s.empty()) s += '.';
      s += p.key;
    }
  }
  return s;
}

void Fail(ErrorCode code, const Path& path, std::string_view what) {
  std::string message = path.Render();
  message += ": ";
  message += what;
  throw Failure{code, std::move(message)};
}

void FailType(const Path& path, std::string_view expected, const Json& value) {
  std::string what = "expected ";
  what += expected;
  what += ", got ";
  what += TypeName(value);
  Fail(ErrorCode::kBadField, path, what);
}

const Json* Find(const Json& object, std::string_view key) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return nullptr;
  return &*it;
}

const Json& Need(const Json& object, std::string_view key, const Path& path) {
  const auto it = object.find(key);
  if (it == object.end()) Fail(ErrorCode::kMissingField, path.Field(key), "missing field");
  return *it;
}

std::int64_t ReadInt(const Json& value, const Path& path, std::int64_t min, std::int64_t max) {
  std::int64_t v = 0;
  if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(max)) {
      Fail(ErrorCode::kBadField, path, "must be <= " + std::to_string(max) + ", got " + NumberText(value));
    }
    v = static_cast<std::int64_t>(u);
  } else if (value.is_number_integer()) {
    v = value.get<std::int64_t>();
  } else if (value.is_number_float()) {
    const double d = value.get<double>();
    if (!std::isfinite(d)) Fail(ErrorCode::kBadField, path, "number is not finite");
    if (d != std::trunc(d)) Fail(ErrorCode::kBadField, path, "expected an integer, got " + NumberText(value));
    // 2^63 bounds the int64 range exactly
    if (!(d >= -9223372036854775808.0 && d < 9223372036854775808.0)) {
      Fail(ErrorCode::kBadField, path, "integer out of range, got " + NumberText(value));
    }
    v = static_cast<std::int64_t>(d);
  } else {
    FailType(path, "an integer", value);
  }
  if (v < min) Fail(ErrorCode::kBadField, path, "must be >= " + std::to_string(min) + ", got " + std::to_string(v));
  if (v > max) Fail(ErrorCode::kBadField, path, "must be <= " + std::to_string(max) + ", got " + std::to_string(v));
  return v;
}

double ReadDouble(const Json& value, const Path& path) {
  if (!value.is_number()) FailType(path, "a number", value);
  const double d = value.get<double>();
  if (!std::isfinite(d)) Fail(ErrorCode::kBadField, path, "number is not finite");
  return d;
}

bool ReadBool(const Json& value, const Path& path) {
  if (!value.is_boolean()) FailType(path, "a boolean", value);
  return value.get<bool>();
}

const std::string& ReadString(const Json& value, const Path& path) {
  if (!value.is_string()) FailType(path, "a string", value);
  return value.get_ref<const std::string&>();
}

const Json& ReadArray(const Json& value, const Path& path, std::optional<std::size_t> size) {
  if (!value.is_array()) FailType(path, "an array", value);
  if (size && value.size() != *size) {
    Fail(ErrorCode::kBadField, path,
         "expected " + std::to_string(*size) + " elements, got " + std::to_string(value.size()));
  }
  return value;
}

const Json& ReadObject(const Json& value, const Path& path) {
  if (!value.is_object()) FailType(path, "an object", value);
  return value;
}

void ReadDoubles(const Json& value, const Path& path, double* out, std::size_t n, std::string_view what) {
  if (!value.is_array()) FailType(path, "an array of " + std::to_string(n) + " " + std::string(what), value);
  if (value.size() != n) {
    Fail(ErrorCode::kBadField, path,
         "expected " + std::to_string(n) + " " + std::string(what) + ", got " + std::to_string(value.size()));
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = ReadDouble(value[i], path.Index(i));
}

int ReadRobotId(const Json& value, const Path& path) { return static_cast<int>(ReadInt(value, path, 0, INT_MAX)); }

DatagramId ReadDatagramId(const Json& value, const Path& path) {
  const Json& pair = ReadArray(value, path);
  if (pair.size() != 2) {
    Fail(ErrorCode::kBadField, path, "expected [sender, seq], got " + std::to_string(pair.size()) + " elements");
  }
  DatagramId id;
  id.sender = ReadRobotId(pair[0], path.Index(0));
  id.seq = static_cast<std::uint32_t>(ReadInt(pair[1], path.Index(1), 0, UINT32_MAX));
  return id;
}

void WriteDatagram(const CrumbDatagram& datagram, std::string& out) {
  ObjectWriter w(out);
  w.Key("type") += "\"crumbs\"";
  AppendInt(w.Key("v"), kDatagramVersion);
  AppendString(w.Key("run"), datagram.run);
  AppendInt(w.Key("sender"), datagram.sender);
  AppendUint(w.Key("seq"), datagram.seq);
  AppendInt(w.Key("part"), datagram.part);
  AppendInt(w.Key("parts"), datagram.parts);
  std::string& s = w.Key("crumbs");
  s += '[';
  bool first = true;
  for (const Crumb& c : datagram.crumbs) {
    if (!first) s += ',';
    first = false;
    s += '[';
    AppendDouble(s, c.x_m);
    s += ',';
    AppendDouble(s, c.y_m);
    s += ',';
    AppendDouble(s, c.heading_rad);
    s += ',';
    AppendDouble(s, c.time_s);
    s += ']';
  }
  s += ']';
  w.Close();
}

CrumbDatagram ReadDatagram(const Json& value, const Path& path) {
  const Json& o = ReadObject(value, path);

  // type and version first: a datagram of another kind or version is not read further
  const std::string& type = ReadString(Need(o, "type", path), path.Field("type"));
  if (type != "crumbs") Fail(ErrorCode::kUnknownType, path.Field("type"), "expected \"crumbs\", got \"" + type + "\"");
  const std::int64_t version = ReadInt(Need(o, "v", path), path.Field("v"), INT64_MIN, INT64_MAX);
  if (version != kDatagramVersion) {
    Fail(ErrorCode::kVersionMismatch, path.Field("v"),
         "datagram version " + std::to_string(version) + ", expected " + std::to_string(kDatagramVersion));
  }

  // header
  CrumbDatagram d;
  d.run = ReadString(Need(o, "run", path), path.Field("run"));
  d.sender = ReadRobotId(Need(o, "sender", path), path.Field("sender"));
  d.seq = static_cast<std::uint32_t>(ReadInt(Need(o, "seq", path), path.Field("seq"), 0, UINT32_MAX));
  d.parts = static_cast<int>(ReadInt(Need(o, "parts", path), path.Field("parts"), 1, INT_MAX));
  d.part = static_cast<int>(ReadInt(Need(o, "part", path), path.Field("part"), 0, INT_MAX));
  if (d.part >= d.parts) {
    Fail(ErrorCode::kBadField, path.Field("part"),
         "must be < parts (" + std::to_string(d.parts) + "), got " + std::to_string(d.part));
  }

  // crumbs: [[x_m, y_m, heading_rad, time_s], ...]
  const Path crumbs_path = path.Field("crumbs");
  const Json& list = ReadArray(Need(o, "crumbs", path), crumbs_path);
  d.crumbs.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    double q[4];
    ReadDoubles(list[i], crumbs_path.Index(i), q, 4, "numbers [x_m, y_m, heading_rad, time_s]");
    d.crumbs.push_back(Crumb{q[0], q[1], q[2], q[3]});
  }
  return d;
}

void WriteDatagramIds(const std::vector<DatagramId>& ids, std::string& out) {
  out += '[';
  bool first = true;
  for (const DatagramId& id : ids) {
    if (!first) out += ',';
    first = false;
    out += '[';
    AppendInt(out, id.sender);
    out += ',';
    AppendUint(out, id.seq);
    out += ']';
  }
  out += ']';
}

}  // namespace arena::protocol::detail
