// Lines a client sends, as the server decodes them: any bytes give a value or a DecodeError,
// and a decoded message survives an encode/decode round trip unchanged.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "arena/protocol/codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const auto first = arena::protocol::DecodeClient(line);
  if (!first.ok()) return 0;
  const std::string encoded = arena::protocol::Encode(first.value());
  const auto second = arena::protocol::DecodeClient(encoded);
  if (!second.ok() || arena::protocol::Encode(second.value()) != encoded) std::abort();
  return 0;
}
