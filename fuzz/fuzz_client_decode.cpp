// Lines a client sends, as the server decodes them (round_trip.h).
#include "arena/protocol/codec.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  arena::fuzz::CheckRoundTrip(
      data, size, [](std::string_view line) { return arena::protocol::DecodeClient(line); },
      [](const auto& message) { return arena::protocol::Encode(message); });
  return 0;
}
