// The crumb channel: datagrams of crumbs broadcast over UDP between controllers (PROTOCOL.md, section 9).
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "arena/protocol/constants.h"
#include "arena/protocol/error.h"

namespace arena::protocol {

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
  std::string run;          ///< run id of the server's run; receivers ignore other runs
  int sender = 0;           ///< robot id of the announcing robot, >= 0
  std::uint32_t seq = 0;    ///< unique per sender and increasing; every chunk has its own
  int part = 0;             ///< 0-based index of this chunk within the announcement
  int parts = 1;            ///< number of chunks in the announcement, >= 1
  std::vector<Crumb> crumbs;

  friend bool operator==(const CrumbDatagram&, const CrumbDatagram&) = default;
};

/// Returns the id (sender, seq) of a datagram.
inline DatagramId IdOf(const CrumbDatagram& datagram) { return {datagram.sender, datagram.seq}; }

/// Splits crumbs, in order, into datagrams with seq first_seq, first_seq + 1, ... that each encode to at most max_bytes; an empty list yields no datagrams; throws std::invalid_argument when max_bytes cannot hold even one crumb.
std::vector<CrumbDatagram> ChunkCrumbs(std::string_view run, int sender, std::uint32_t first_seq,
                                       const std::vector<Crumb>& crumbs,
                                       std::size_t max_bytes = kMaxDatagramBytes);

/// Encodes a datagram as compact JSON text without a terminator; non-finite numbers (a caller bug) become null, which receivers reject.
std::string EncodeDatagram(const CrumbDatagram& datagram);

/// Decodes one received datagram; fails with line_too_long (over kMaxDatagramBytes), malformed_json, unknown_type ("type" is not "crumbs"), version_mismatch ("v" is not 1), missing_field or bad_field (e.g. a non-finite number).
DecodeResult<CrumbDatagram> DecodeDatagram(std::string_view text);

}  // namespace arena::protocol
