// arena-machine-probe: what this machine gives a program at the moment, as CSV rows
//   measure,working_set_mib,value
// - clock_ghz: the core's clock, from a chain of dependent integer additions (one cycle each; on
//   x86-64 and AArch64);
// - adds_per_cycle: independent additions a cycle, the core's integer units this program gets (all
//   of them, or what a thread of another tenant on the same core leaves);
// - ns_per_load at each working-set size: a chase through a random cycle of cache lines (each
//   load's address is the last load's value, so no two are in flight together);
// - read_gb_per_s at the largest size: the same memory summed in order, the prefetchers ahead.
// On a shared machine they change by the hour: the clock with the host's load, the integer units
// and a core's own caches with another tenant's thread on the same core, the last-level cache with
// what other tenants keep in it. `bench/run` and `bench/hours` record these rows beside
// arena-bench's; bench/README.md says which slow hours they explain and which not.
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "arena/cli.h"

namespace {

using Clock = std::chrono::steady_clock;

// calls round() until min_seconds have passed: the rounds and the seconds they took
template <typename Round>
std::pair<uint64_t, double> Repeat(double min_seconds, Round round) {
  const auto begin = Clock::now();
  uint64_t rounds = 0;
  double elapsed = 0;
  do {
    round();
    ++rounds;
    elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
  } while (elapsed < min_seconds);
  return {rounds, elapsed};
}

#if defined(__x86_64__) || defined(__aarch64__)
constexpr bool kHasClock = true;
// cycles per ns of 8 dependent additions a round, for at least min_seconds
double ClockGhz(double min_seconds) {
  constexpr int kChains = 1 << 20;  // a round: 2^20 chains of 8
  constexpr int kAdds = 8 * kChains;
  uint64_t x = 0;
  const auto [rounds, elapsed] = Repeat(min_seconds, [&] {
    for (int i = 0; i < kChains; ++i) {
#if defined(__x86_64__)
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
          : "+r"(x));
#else
      asm volatile(
          "add %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\t"
          "add %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1\n\tadd %0, %0, #1"
          : "+r"(x));
#endif
    }
  });
  if (x != kAdds * rounds) std::abort();
  return double(kAdds) * double(rounds) / (elapsed * 1e9);
}

// additions per ns of 8 independent chains, one addition each a step, for at least min_seconds:
// as many a cycle as the core has integer units (4 on Zen 3) when the core is this program's
// alone, fewer when a thread of another tenant shares it (SMT), which the dependent chain above
// does not show: its one addition a cycle leaves the other units free
double IndependentAddsPerNs(double min_seconds) {
  constexpr int kSteps = 1 << 20;  // a round: 2^20 steps of 8 additions
  constexpr int kAdds = 8 * kSteps;
  uint64_t a = 0, b = 0, c = 0, d = 0, e = 0, f = 0, g = 0, h = 0;
  const auto [rounds, elapsed] = Repeat(min_seconds, [&] {
    for (int i = 0; i < kSteps; ++i) {
#if defined(__x86_64__)
      asm volatile(
          "add $1, %0\n\tadd $1, %1\n\tadd $1, %2\n\tadd $1, %3\n\t"
          "add $1, %4\n\tadd $1, %5\n\tadd $1, %6\n\tadd $1, %7"
          : "+r"(a), "+r"(b), "+r"(c), "+r"(d), "+r"(e), "+r"(f), "+r"(g), "+r"(h));
#else
      asm volatile(
          "add %0, %0, #1\n\tadd %1, %1, #1\n\tadd %2, %2, #1\n\tadd %3, %3, #1\n\t"
          "add %4, %4, #1\n\tadd %5, %5, #1\n\tadd %6, %6, #1\n\tadd %7, %7, #1"
          : "+r"(a), "+r"(b), "+r"(c), "+r"(d), "+r"(e), "+r"(f), "+r"(g), "+r"(h));
#endif
    }
  });
  if (a + b + c + d + e + f + g + h != kAdds * rounds) std::abort();
  return double(kAdds) * double(rounds) / (elapsed * 1e9);
}
#else
constexpr bool kHasClock = false;  // the chains are written for x86-64 and AArch64 only: no clock rows elsewhere
double ClockGhz(double) { return 0; }
double IndependentAddsPerNs(double) { return 0; }
#endif

struct alignas(64) Line {
  const Line* next;
};

struct FreeDeleter {
  void operator()(Line* p) const { std::free(p); }
};
using Lines = std::unique_ptr<Line[], FreeDeleter>;

// `count` lines on huge pages, advised before the first touch as the clearance field is: the
// chase then measures the caches and memory, not the TLB
Lines AllocateLines(size_t count) {
  constexpr size_t kHuge = size_t(2) << 20;
  const size_t bytes = (count * sizeof(Line) + kHuge - 1) / kHuge * kHuge;
  Lines lines(static_cast<Line*>(std::aligned_alloc(kHuge, bytes)));
  if (!lines) throw std::bad_alloc();
  madvise(lines.get(), bytes, MADV_HUGEPAGE);
  return lines;
}

// ns per load of a chase through `count` lines in one random cycle (Sattolo's shuffle)
double ChaseNs(size_t count, double min_seconds, uint64_t seed) {
  const Lines lines = AllocateLines(count);
  std::vector<uint32_t> cycle(count);
  std::iota(cycle.begin(), cycle.end(), 0u);
  std::mt19937_64 rng(seed);
  for (size_t i = count - 1; i > 0; --i)
    std::swap(cycle[i], cycle[std::uniform_int_distribution<size_t>(0, i - 1)(rng)]);
  for (size_t i = 0; i < count; ++i) lines[i].next = &lines[cycle[i]];
  const Line* p = &lines[0];
  for (size_t i = 0; i < count; ++i) p = p->next;  // warm: every line once
  constexpr int kLoads = 1 << 20;                  // a round
  const auto [rounds, elapsed] = Repeat(min_seconds, [&] {
    for (int i = 0; i < kLoads; ++i) p = p->next;
  });
  if (p == nullptr) std::abort();  // keeps the chase: its result is used
  return elapsed * 1e9 / (double(kLoads) * double(rounds));
}

// GB per second of summing `count` lines, 8 words each, in order
double ReadGbPerS(size_t count, double min_seconds) {
  const Lines lines = AllocateLines(count);
  auto* words = reinterpret_cast<uint64_t*>(lines.get());
  const size_t n = count * sizeof(Line) / sizeof(uint64_t);
  for (size_t i = 0; i < n; ++i) words[i] = i;
  uint64_t sum = 0;
  // a line a step, its words added as a tree: one addition a line waits on the last
  const auto [passes, elapsed] = Repeat(min_seconds, [&] {
    for (size_t i = 0; i < n; i += 8) {
      const uint64_t* w = words + i;
      sum += ((w[0] + w[1]) + (w[2] + w[3])) + ((w[4] + w[5]) + (w[6] + w[7]));
    }
  });
  if (sum != passes * (n * (n - 1) / 2)) std::abort();  // keeps the sum: its result is used
  return double(passes * n * sizeof(uint64_t)) / (elapsed * 1e9);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The core's clock, the load latency at several working-set sizes and the read bandwidth, as CSV"};
  std::vector<double> sizes_mib = {0.25, 2, 8, 32, 128};
  double min_seconds = 0.5;
  uint64_t seed = 1;
  std::string log_level = "warn";
  arena::cli::AddStandardOptions(app, "arena-machine-probe", log_level);
  app.add_option("--mib", sizes_mib, "working-set sizes, MiB")->delimiter(',')->check(CLI::Range(1.0 / 1024, 65536.0));
  app.add_option("--min-seconds", min_seconds, "minimum time per measure")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the cycles' shuffles");
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-machine-probe", log_level);
  std::cout << "measure,working_set_mib,value\n";
  if (kHasClock) {
    const double ghz = ClockGhz(min_seconds);
    std::cout << "clock_ghz,," << ghz << std::endl;
    std::cout << "adds_per_cycle,," << IndependentAddsPerNs(min_seconds) / ghz << std::endl;
  }
  auto lines_in = [](double mib) { return std::max<size_t>(2, size_t(mib * (1 << 20)) / sizeof(Line)); };
  double mib = 0;
  try {
    for (const double size : sizes_mib) {
      mib = size;
      const double ns = ChaseNs(lines_in(mib), min_seconds, seed);  // before the row: a failure leaves no half row
      std::cout << "ns_per_load," << mib << ',' << ns << std::endl;
    }
    mib = *std::max_element(sizes_mib.begin(), sizes_mib.end());
    const double gb_per_s = ReadGbPerS(lines_in(mib), min_seconds);
    std::cout << "read_gb_per_s," << mib << ',' << gb_per_s << std::endl;
  } catch (const std::bad_alloc&) {
    std::cerr << "arena-machine-probe: cannot allocate a working set of " << mib << " MiB\n";
    return 1;
  }
}
