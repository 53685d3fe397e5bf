// Crumb-channel datagrams, as a controller decodes them (round_trip.h).
#include "arena/protocol/crumbs.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  arena::fuzz::CheckRoundTrip(
      data, size, [](std::string_view line) { return arena::protocol::DecodeDatagram(line); },
      [](const auto& message) { return arena::protocol::EncodeDatagram(message); });
  return 0;
}
