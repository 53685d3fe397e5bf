// The crumb channel: datagrams of crumbs broadcast over UDP between controllers (PROTOCOL.md, section 9).
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "arena/protocol/constants.h"
#include "arena/protocol/error.h"

namespace arena::protocol {

/// Bytes of a crumb key (welcome's crumb_key is their 64 lowercase hex digits).
inline constexpr std::size_t kCrumbKeyBytes = 32;

/// Bytes a signature adds to a datagram: `,"mac":"` then 64 hex digits then `"`, before the closing brace.
inline constexpr std::size_t kMacFieldBytes = 73;

/// Largest unsigned datagram that a signature still keeps within kMaxDatagramBytes; senders chunk to it.
inline constexpr std::size_t kMaxUnsignedDatagramBytes = kMaxDatagramBytes - kMacFieldBytes;

/// One landmark in localization space (paper, section 4): a pose estimate and when it was recorded.
struct Crumb {
  double x_m = 0.0;          ///< world x of the estimate, metres
  double y_m = 0.0;          ///< world y of the estimate, metres
  double heading_rad = 0.0;  ///< heading estimate, radians, counter-clockwise from +x
  double time_s = 0.0;       ///< simulated time the crumb was dropped, seconds

  friend bool operator==(const Crumb&, const Crumb&) = default;
};

/// Names one datagram: its sender and that sender's sequence number; ordered by sender, then seq.
struct DatagramId {
  int sender = 0;
  std::uint32_t seq = 0;

  friend auto operator<=>(const DatagramId&, const DatagramId&) = default;
};

/// One crumb datagram: a chunk (part of parts) of the crumb list a robot announced.
struct CrumbDatagram {
  std::string run;        ///< run id of the server's run; receivers ignore other runs
  int sender = 0;         ///< robot id of the announcing robot, >= 0
  std::uint32_t seq = 0;  ///< unique per sender and increasing; every chunk has its own
  int part = 0;           ///< 0-based index of this chunk within the announcement
  int parts = 1;          ///< number of chunks in the announcement, >= 1
  std::vector<Crumb> crumbs;

  friend bool operator==(const CrumbDatagram&, const CrumbDatagram&) = default;
};

/// Returns the id (sender, seq) of a datagram.
inline DatagramId IdOf(const CrumbDatagram& datagram) { return {datagram.sender, datagram.seq}; }

/// Splits crumbs, in order, into datagrams with seq first_seq, first_seq + 1, ... that each encode to at most
/// max_bytes; an empty list yields no datagrams; throws std::invalid_argument when max_bytes cannot hold even one
/// crumb.
std::vector<CrumbDatagram> ChunkCrumbs(std::string_view run, int sender, std::uint32_t first_seq,
                                       const std::vector<Crumb>& crumbs, std::size_t max_bytes = kMaxDatagramBytes);

/// Encodes a datagram as compact JSON text without a terminator; non-finite numbers (a caller bug) become null, which
/// receivers reject.
std::string EncodeDatagram(const CrumbDatagram& datagram);

/// Decodes one received datagram; fails with line_too_long (over kMaxDatagramBytes), malformed_json, unknown_type
/// ("type" is not "crumbs"), version_mismatch ("v" is not 1), missing_field or bad_field (e.g. a non-finite number).
DecodeResult<CrumbDatagram> DecodeDatagram(std::string_view text);

/// Draws a fresh per-run crumb key from std::random_device (not a simulation draw), as 64 lowercase hex digits.
std::string NewCrumbKey();

/// True when key_hex is exactly 64 hex digits, the form of welcome's crumb_key.
bool IsCrumbKey(std::string_view key_hex);

/// Signs an encoded datagram (a JSON object ending in "}"): inserts `,"mac":"<hex>"` before the closing brace, where
/// hex is the lowercase HMAC-SHA256 of text under the key's 32 bytes; throws std::invalid_argument on a bad key or
/// text.
std::string SignDatagram(std::string_view text, std::string_view key_hex);

/// The text that was signed when received ends in a mac field holding its HMAC-SHA256 under key_hex; std::nullopt
/// otherwise (missing, malformed or wrong mac, bad key).
std::optional<std::string> VerifyDatagram(std::string_view received, std::string_view key_hex);

}  // namespace arena::protocol
