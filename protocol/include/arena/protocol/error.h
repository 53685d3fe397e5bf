// Error codes of the wire protocol and the result type every decoder returns.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace arena::protocol {

/// Every error code the protocol names; the wire spelling is the snake_case form (see ToString).
enum class ErrorCode {
  kMalformedJson,
  kUnknownType,
  kMissingField,
  kBadField,
  kLineTooLong,
  kVersionMismatch,
  kNoSuchRobot,
  kRobotTaken,
  kNotJoined,
  kAlreadyJoined,
  kNotOwner,
  kRateLimited,
  kServerFull,
  kStaleTick,
  kRobotFailed,
  kInternal,
};

/// Returns the wire spelling of a code, e.g. "bad_field"; the view points at static storage.
std::string_view ToString(ErrorCode code);

/// Parses the wire spelling of an enum (ErrorCode, Mode); std::nullopt when the text names no value.
template <typename E>
std::optional<E> FromString(std::string_view text);

/// Parses an error code's wire spelling, e.g. "stale_tick" -> ErrorCode::kStaleTick.
template <>
std::optional<ErrorCode> FromString<ErrorCode>(std::string_view text);

/// Why a line or datagram could not be decoded: a code and a message naming the field.
struct DecodeError {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;  ///< e.g. "demand.speed_mps: expected a number, got string"

  friend bool operator==(const DecodeError&, const DecodeError&) = default;
};

/// Either a decoded value or the DecodeError that explains why there is none.
template <typename T>
class DecodeResult {
 public:
  /// Wraps a successfully decoded value.
  DecodeResult(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit on purpose

  /// Wraps a decoding failure.
  DecodeResult(DecodeError error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  /// True when the result holds a value.
  bool ok() const { return v_.index() == 0; }

  /// True when the result holds a value.
  explicit operator bool() const { return ok(); }

  /// The decoded value; only valid when ok().
  const T& value() const& { return std::get<0>(v_); }

  /// The decoded value; only valid when ok().
  T& value() & { return std::get<0>(v_); }

  /// The decoded value, moved out; only valid when ok().
  T&& value() && { return std::get<0>(std::move(v_)); }

  /// The failure; only valid when !ok().
  const DecodeError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, DecodeError> v_;
};

}  // namespace arena::protocol
