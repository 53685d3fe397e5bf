// Datagram authentication (PROTOCOL.md, section 9): HMAC-SHA256 under the per-run key from welcome.
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <array>
#include <random>
#include <stdexcept>

#include "arena/protocol/crumbs.h"

namespace arena::protocol {

namespace {

constexpr std::string_view kHexDigits = "0123456789abcdef";
constexpr std::string_view kMacOpen = ",\"mac\":\"";
constexpr std::string_view kMacClose = "\"}";
constexpr std::size_t kMacHexDigits = 64;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string ToHex(const unsigned char* bytes, std::size_t n) {
  std::string out;
  out.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out += kHexDigits[bytes[i] >> 4];
    out += kHexDigits[bytes[i] & 0xf];
  }
  return out;
}

std::array<unsigned char, kCrumbKeyBytes> KeyBytes(std::string_view key_hex) {
  std::array<unsigned char, kCrumbKeyBytes> key{};
  for (std::size_t i = 0; i < kCrumbKeyBytes; ++i)
    key[i] = static_cast<unsigned char>(HexValue(key_hex[2 * i]) * 16 + HexValue(key_hex[2 * i + 1]));
  return key;
}

// lowercase hex of HMAC-SHA256(key, text)
std::string Mac(std::string_view text, std::string_view key_hex) {
  const auto key = KeyBytes(key_hex);
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (!HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), reinterpret_cast<const unsigned char*>(text.data()),
            text.size(), digest.data(), &length)) {
    throw std::runtime_error("HMAC-SHA256 failed");
  }
  return ToHex(digest.data(), length);
}

}  // namespace

std::string NewCrumbKey() {
  std::random_device device;
  std::array<unsigned char, kCrumbKeyBytes> key{};
  for (auto& byte : key) byte = static_cast<unsigned char>(device() & 0xff);
  return ToHex(key.data(), key.size());
}

bool IsCrumbKey(std::string_view key_hex) {
  if (key_hex.size() != 2 * kCrumbKeyBytes) return false;
  for (char c : key_hex)
    if (HexValue(c) < 0) return false;
  return true;
}

std::string SignDatagram(std::string_view text, std::string_view key_hex) {
  if (!IsCrumbKey(key_hex)) throw std::invalid_argument("SignDatagram: the key is not 64 hex digits");
  if (text.empty() || text.back() != '}') throw std::invalid_argument("SignDatagram: the text is not a JSON object");
  std::string out(text.substr(0, text.size() - 1));
  out += kMacOpen;
  out += Mac(text, key_hex);
  out += kMacClose;
  return out;
}

std::optional<std::string> VerifyDatagram(std::string_view received, std::string_view key_hex) {
  const std::size_t tail = kMacOpen.size() + kMacHexDigits + kMacClose.size();
  if (!IsCrumbKey(key_hex) || received.size() < tail + 1) return std::nullopt;
  const std::size_t start = received.size() - tail;
  if (received.substr(start, kMacOpen.size()) != kMacOpen || !received.ends_with(kMacClose)) return std::nullopt;
  const std::string_view mac = received.substr(start + kMacOpen.size(), kMacHexDigits);
  std::string signed_text(received.substr(0, start));
  signed_text += '}';
  const std::string want = Mac(signed_text, key_hex);
  // constant time, so that timing does not reveal how much of a guess was right
  if (CRYPTO_memcmp(want.data(), mac.data(), kMacHexDigits) != 0) return std::nullopt;
  return signed_text;
}

}  // namespace arena::protocol
