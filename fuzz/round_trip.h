#pragma once
// The property the decoder harnesses share: any bytes decode to a value or a DecodeError, and a
// decoded value survives an encode/decode round trip with the same encoding.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace arena::fuzz {

/// Decodes the bytes; aborts (a finding) when a decoded value does not round-trip.
template <typename Decode, typename Encode>
void CheckRoundTrip(const uint8_t* data, size_t size, Decode decode, Encode encode) {
  const auto first = decode(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!first.ok()) return;
  const std::string encoded = encode(first.value());
  const auto second = decode(encoded);
  if (!second.ok() || encode(second.value()) != encoded) std::abort();
}

}  // namespace arena::fuzz
