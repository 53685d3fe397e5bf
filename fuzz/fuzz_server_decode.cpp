// Lines the server sends, as a client decodes them (round_trip.h); and the sensor fast path
// held to the general decoder: whatever it takes, the general decoder reads the same.
#include <cstdlib>

#include "arena/protocol/codec.h"
#include "codec_internal.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  arena::fuzz::CheckRoundTrip(
      data, size, [](std::string_view line) { return arena::protocol::DecodeServer(line); },
      [](const auto& message) { return arena::protocol::Encode(message); });
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  arena::protocol::Sensor fast;
  if (arena::protocol::detail::FastDecodeSensorForTest(line, fast)) {
    const auto general = arena::protocol::detail::DecodeServerGeneralForTest(line);
    if (!general.ok() || arena::protocol::Encode(general.value()) != arena::protocol::Encode(fast)) std::abort();
  }
  return 0;
}
