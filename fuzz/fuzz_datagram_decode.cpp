// Crumb-channel datagrams, as a controller receives them: the MAC check, then the decoder (round_trip.h).
#include <cstdlib>
#include <string>

#include "arena/protocol/crumbs.h"
#include "round_trip.h"

namespace {
// any fixed key: a forger does not know it, so what matters is that checking never misbehaves
constexpr char kKey[] = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace p = arena::protocol;
  const std::string_view received(reinterpret_cast<const char*>(data), size);
  // a datagram that verifies is exactly the signature of the text it yields
  if (const auto text = p::VerifyDatagram(received, kKey); text && p::SignDatagram(*text, kKey) != received)
    std::abort();
  arena::fuzz::CheckRoundTrip(
      data, size, [](std::string_view line) { return p::DecodeDatagram(line); },
      [](const auto& message) { return p::EncodeDatagram(message); });
  // a decoded datagram, signed, verifies to its encoding and still decodes
  if (const auto decoded = p::DecodeDatagram(received); decoded.ok()) {
    const std::string encoded = p::EncodeDatagram(decoded.value());
    const auto text = p::VerifyDatagram(p::SignDatagram(encoded, kKey), kKey);
    if (!text || *text != encoded) std::abort();
  }
  return 0;
}
