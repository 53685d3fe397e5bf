// Crumb-channel datagrams as a controller decodes them: any bytes give a value or a
// DecodeError, and a decoded datagram survives an encode/decode round trip unchanged.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "arena/protocol/crumbs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto first = arena::protocol::DecodeDatagram(text);
  if (!first.ok()) return 0;
  const std::string encoded = arena::protocol::EncodeDatagram(first.value());
  const auto second = arena::protocol::DecodeDatagram(encoded);
  if (!second.ok() || arena::protocol::EncodeDatagram(second.value()) != encoded) std::abort();
  return 0;
}
