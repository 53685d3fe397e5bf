#include "arena/protocol/framer.h"

#include <cstdint>
#include <utility>

namespace arena::protocol {

LineFramer::LineFramer(std::size_t max_line_bytes)
    : max_line_bytes_(max_line_bytes < SIZE_MAX ? max_line_bytes : SIZE_MAX - 1) {}

void LineFramer::Feed(std::string_view bytes) {
  while (!bytes.empty()) {
    const std::size_t newline = bytes.find('\n');

    // the tail of an over-long line is dropped up to and including its '\n'
    if (discarding_) {
      if (newline == std::string_view::npos) return;
      bytes.remove_prefix(newline + 1);
      discarding_ = false;
      continue;
    }

    // no '\n' yet: keep the bytes unless the line is already certain to be too long; a
    // partial line of max + 1 bytes may still end in "\r\n", so it is kept if its last byte is '\r'
    if (newline == std::string_view::npos) {
      const std::size_t total = partial_.size() + bytes.size();
      const bool too_long = total > max_line_bytes_ + 1 || (total == max_line_bytes_ + 1 && bytes.back() != '\r');
      if (too_long) {
        partial_.clear();
        discarding_ = true;
        EmitTooLong();
        return;
      }
      partial_.append(bytes);
      return;
    }

    // a complete line: the buffered part and this chunk up to the '\n'
    std::string_view head = bytes.substr(0, newline);
    bytes.remove_prefix(newline + 1);
    if (partial_.empty()) {
      EmitLine(head);
    } else if (partial_.size() + head.size() > max_line_bytes_ + 1) {
      partial_.clear();
      EmitTooLong();
    } else {
      partial_.append(head);
      EmitLine(partial_);
      partial_.clear();
    }
  }
}

void LineFramer::EmitLine(std::string_view line) {
  // strip one '\r' of a "\r\n" terminator, then judge the length
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.size() > max_line_bytes_) {
    EmitTooLong();
    return;
  }
  if (line.empty()) return;
  events_.push_back(FramerEvent{FramerEvent::Kind::kLine, std::string(line)});
}

void LineFramer::EmitTooLong() {
  ++lines_too_long_;
  events_.push_back(FramerEvent{FramerEvent::Kind::kLineTooLong, {}});
}

std::optional<FramerEvent> LineFramer::Pop() {
  if (events_.empty()) return std::nullopt;
  FramerEvent event = std::move(events_.front());
  events_.pop_front();
  return event;
}

void LineFramer::Reset() {
  partial_.clear();
  events_.clear();
  discarding_ = false;
}

}  // namespace arena::protocol
