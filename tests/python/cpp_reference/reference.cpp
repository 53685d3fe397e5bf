// Prints reference values from the C++ libraries for the Python client's tests (tests/python):
//   reference rng SEED STREAM N     N lines "next uniform(-pi,pi) normal" of three generators Rng(SEED, STREAM)
//   reference doubles               reads 16-hex-digit bit patterns, one a line, prints AppendDouble of each
//   reference chunk RUN SENDER SEQ MAX  reads crumbs "x y h t" (as bit patterns), prints EncodeDatagram of each chunk
// Built by CMake as arena-test-reference (tests/CMakeLists.txt).
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "arena/core/rng.h"
#include "arena/protocol/crumbs.h"
#include "json.h"

static double FromBits(const std::string& hex) {
  uint64_t bits = std::stoull(hex, nullptr, 16);
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

int main(int argc, char** argv) {
  if (argc >= 5 && std::string(argv[1]) == "rng") {
    const uint64_t seed = std::stoull(argv[2]), stream = std::stoull(argv[3]);
    const int n = std::stoi(argv[4]);
    arena::Rng a(seed, stream), b(seed, stream), c(seed, stream);
    for (int i = 0; i < n; ++i) {
      const uint64_t next = a.Next();
      const double u = b.Uniform(-std::numbers::pi, std::numbers::pi);
      const double z = c.Normal();
      std::printf("%" PRIu64 " %.17g %.17g\n", next, u, z);
    }
    return 0;
  }
  if (argc >= 2 && std::string(argv[1]) == "doubles") {
    std::string line;
    while (std::getline(std::cin, line)) {
      std::string out;
      arena::protocol::detail::AppendDouble(out, FromBits(line));
      std::cout << out << "\n";
    }
    return 0;
  }
  if (argc >= 6 && std::string(argv[1]) == "chunk") {
    std::vector<arena::protocol::Crumb> crumbs;
    std::string x, y, h, t;
    while (std::cin >> x >> y >> h >> t) crumbs.push_back({FromBits(x), FromBits(y), FromBits(h), FromBits(t)});
    auto chunks = arena::protocol::ChunkCrumbs(argv[2], std::stoi(argv[3]), uint32_t(std::stoul(argv[4])), crumbs,
                                               std::stoul(argv[5]));
    for (const auto& d : chunks) std::cout << arena::protocol::EncodeDatagram(d) << "\n";
    return 0;
  }
  std::fprintf(stderr, "usage: reference rng SEED STREAM N | doubles | chunk RUN SENDER SEQ MAX\n");
  return 2;
}
