// Splitting a TCP byte stream into lines, with a bound on line length.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <string_view>

#include "arena/protocol/messages.h"

namespace arena::protocol {

/// One thing the framer found in the stream.
struct FramerEvent {
  enum class Kind {
    kLine,         ///< a complete line, without its "\n" or "\r\n"
    kLineTooLong,  ///< a line exceeded the limit; its bytes up to the next "\n" are discarded
  };
  Kind kind = Kind::kLine;
  std::string line;  ///< the line (kLine only)

  friend bool operator==(const FramerEvent&, const FramerEvent&) = default;
};

/// Cuts a byte stream into "\n"-terminated lines; skips empty lines; reports an over-long line once, then
/// resynchronizes at the next "\n".
class LineFramer {
 public:
  /// Creates a framer accepting lines of up to max_line_bytes bytes, terminator excluded.
  explicit LineFramer(std::size_t max_line_bytes = kMaxLineBytes);

  /// Consumes bytes from the stream; they may hold any number of lines and split lines anywhere.
  void Feed(std::string_view bytes);

  /// Takes the oldest pending event, in stream order; std::nullopt when none is pending.
  std::optional<FramerEvent> Pop();

  /// Number of events waiting to be popped.
  std::size_t pending() const { return events_.size(); }

  /// Bytes of an incomplete line held until its "\n" arrives (at most max_line_bytes + 1).
  std::size_t buffered_bytes() const { return partial_.size(); }

  /// True while the rest of an over-long line is being discarded.
  bool discarding() const { return discarding_; }

  /// Over-long lines seen so far.
  std::size_t lines_too_long() const { return lines_too_long_; }

  /// Drops all buffered bytes and pending events, as for a new connection.
  void Reset();

 private:
  void EmitLine(std::string_view line);
  void EmitTooLong();

  std::size_t max_line_bytes_;
  std::string partial_;
  std::deque<FramerEvent> events_;
  bool discarding_ = false;
  std::size_t lines_too_long_ = 0;
};

}  // namespace arena::protocol
