// The TCP line framer: the first two bytes choose a line limit and a chunk size, the rest is
// the stream. Fed in chunks or all at once it must give the same events, never a line over
// the limit or holding "\n", and never buffer more than the limit plus one byte.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "arena/protocol/framer.h"

namespace {

using arena::protocol::FramerEvent;
using arena::protocol::LineFramer;

void Check(bool ok) {
  if (!ok) std::abort();
}

std::vector<FramerEvent> Drain(LineFramer& framer, size_t max_line) {
  std::vector<FramerEvent> events;
  while (auto e = framer.Pop()) {
    if (e->kind == FramerEvent::Kind::kLine)
      Check(!e->line.empty() && e->line.size() <= max_line && e->line.find('\n') == std::string::npos);
    events.push_back(std::move(*e));
  }
  return events;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t max_line = 1 + data[0] % 64;
  const size_t chunk = 1 + data[1] % 16;
  const std::string_view stream(reinterpret_cast<const char*>(data) + 2, size - 2);

  LineFramer whole(max_line);
  whole.Feed(stream);
  const std::vector<FramerEvent> expected = Drain(whole, max_line);

  LineFramer pieces(max_line);
  std::vector<FramerEvent> got;
  for (size_t at = 0; at < stream.size(); at += chunk) {
    pieces.Feed(stream.substr(at, chunk));
    Check(pieces.buffered_bytes() <= max_line + 1);
    for (auto& e : Drain(pieces, max_line)) got.push_back(std::move(e));
  }
  Check(got == expected);
  Check(pieces.lines_too_long() == whole.lines_too_long());
  const auto too_long = std::ranges::count(got, FramerEvent::Kind::kLineTooLong, &FramerEvent::kind);
  Check(size_t(too_long) == pieces.lines_too_long());
  pieces.Reset();
  Check(pieces.buffered_bytes() == 0 && pieces.pending() == 0 && !pieces.discarding());
  return 0;
}
