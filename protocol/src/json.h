// Internal JSON layer: a strict parser into nlohmann::json, a compact writer, and typed field readers.
//
// The parser is simdjson for valid text (measured: bench/README.md, "JSON codec") with nlohmann's
// SAX parser behind it for what simdjson refuses: it bounds the depth, keeps "-0" a negative zero,
// and says where a number too large for a double was, so the error can name the field. Readers
// throw Failure; the public decoders catch it at the edge.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "arena/protocol/crumbs.h"
#include "arena/protocol/error.h"
#include "arena/protocol/messages.h"

namespace simdjson::dom {
class element;
}  // namespace simdjson::dom

namespace arena::protocol::detail {

using Json = nlohmann::json;

/// Deepest nesting of arrays and objects the parser accepts.
inline constexpr int kMaxDepth = 64;

/// Where and why parsing failed.
struct ParseError {
  std::optional<std::size_t> byte;  ///< where it failed, when known
  std::string what;
  /// Set when a number was too large for a double: where it was, e.g. "crumbs[0][3]".
  std::optional<std::string> overflow_path;
  /// The root object's "type", when it was read before the failure.
  std::string root_type;
};

/// Parses exactly one JSON value (surrounding whitespace allowed) into out.
std::optional<ParseError> ParseJson(std::string_view text, Json& out);

/// Parses valid JSON of at most kMaxLineBytes with simdjson (per thread); false when simdjson refuses it or it holds a
/// "-0".
bool FastParse(std::string_view text, simdjson::dom::element& root);

/// The error a decoder reports for a failed parse: bad_field "<root>.<path>: ..." for an overflowing number, else
/// "<prefix>malformed JSON ...".
DecodeError ToDecodeError(const ParseError& error, std::string_view root, std::string_view prefix = {});

// writer

/// Appends s as a quoted JSON string (nlohmann's writer): control characters are escaped, invalid UTF-8 becomes U+FFFD.
void AppendString(std::string& out, std::string_view s);

/// Appends a double in shortest round-trip form; -0 as "-0.0"; non-finite values as null.
void AppendDouble(std::string& out, double value);

/// Appends a signed integer.
void AppendInt(std::string& out, std::int64_t value);

/// Appends an unsigned integer.
void AppendUint(std::string& out, std::uint64_t value);

/// Writes the members of one JSON object, inserting commas.
class ObjectWriter {
 public:
  /// Opens the object.
  explicit ObjectWriter(std::string& out) : out_(out) { out_ += '{'; }

  /// Writes a key that needs no escaping (our literal field names) and the colon.
  std::string& Key(std::string_view key) {
    if (!first_) out_ += ',';
    first_ = false;
    out_ += '"';
    out_ += key;
    out_ += "\":";
    return out_;
  }

  /// Writes any key, escaped, and the colon.
  std::string& EscapedKey(std::string_view key) {
    if (!first_) out_ += ',';
    first_ = false;
    AppendString(out_, key);
    out_ += ':';
    return out_;
  }

  /// Closes the object.
  void Close() { out_ += '}'; }

 private:
  std::string& out_;
  bool first_ = true;
};

// readers

/// A location inside a message, rendered only when something fails, e.g. "demand.crumbs[1].seq".
struct Path {
  const Path* parent = nullptr;
  std::string_view key;
  std::size_t index = 0;
  bool is_index = false;

  /// The location of field key inside this one.
  Path Field(std::string_view k) const { return Path{this, k, 0, false}; }

  /// The location of element i inside this one.
  Path Index(std::size_t i) const { return Path{this, {}, i, true}; }

  /// Renders the location for an error message.
  std::string Render() const;
};

/// What readers throw; the public decoders turn it into a DecodeError.
struct Failure {
  ErrorCode code;
  std::string message;
};

/// Throws a Failure whose message is "<path>: <what>".
[[noreturn]] void Fail(ErrorCode code, const Path& path, std::string_view what);

/// Throws bad_field "<path>: expected <expected>, got <type of value>".
[[noreturn]] void FailType(const Path& path, std::string_view expected, const Json& value);

/// The member key of object, or nullptr when it is absent or null.
const Json* Find(const Json& object, std::string_view key);

/// The member key of object (possibly null, which the typed readers reject); throws missing_field when absent.
const Json& Need(const Json& object, std::string_view key, const Path& path);

/// An integral number in [min, max] (integral floats such as 3.0 count).
std::int64_t ReadInt(const Json& value, const Path& path, std::int64_t min, std::int64_t max);

/// A finite number.
double ReadDouble(const Json& value, const Path& path);

/// A boolean.
bool ReadBool(const Json& value, const Path& path);

/// A string.
const std::string& ReadString(const Json& value, const Path& path);

/// An array, optionally of an exact size.
const Json& ReadArray(const Json& value, const Path& path, std::optional<std::size_t> size = std::nullopt);

/// An object.
const Json& ReadObject(const Json& value, const Path& path);

/// An array of exactly n finite numbers, stored into out[0..n).
void ReadDoubles(const Json& value, const Path& path, double* out, std::size_t n, std::string_view what);

/// A robot id: an integer in [0, INT_MAX].
int ReadRobotId(const Json& value, const Path& path);

/// A datagram id: [sender, seq].
DatagramId ReadDatagramId(const Json& value, const Path& path);

// crumb datagrams, shared by crumbs.cpp and codec.cpp

/// Appends the JSON object of a datagram (no terminator).
void WriteDatagram(const CrumbDatagram& datagram, std::string& out);

/// Reads a datagram object; version_mismatch and unknown_type as DecodeDatagram.
CrumbDatagram ReadDatagram(const Json& value, const Path& path);

/// Appends [[sender,seq],...].
void WriteDatagramIds(const std::vector<DatagramId>& ids, std::string& out);

}  // namespace arena::protocol::detail
