// The crumb channel's datagrams: chunking, encoding, and decoding of received bytes.
#include "arena/protocol/crumbs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

namespace arena::protocol {
namespace {

std::vector<Crumb> Trail(std::size_t n, double start_s = 0.0) {
  std::vector<Crumb> crumbs;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = start_s + 0.1 * static_cast<double>(i);
    crumbs.push_back({2.5 + 0.31 * std::cos(t), 2.5 + 0.29 * t, std::atan2(std::sin(t), std::cos(t)), t});
  }
  return crumbs;
}

std::vector<Crumb> RandomCrumbs(std::size_t n, std::mt19937_64& rng) {
  // full-precision doubles: the longest text per crumb
  std::uniform_real_distribution<double> pos(-1e3, 1e3), ang(-3.14159, 3.14159), time(0, 1e5);
  std::vector<Crumb> crumbs;
  for (std::size_t i = 0; i < n; ++i) crumbs.push_back({pos(rng), pos(rng), ang(rng), time(rng)});
  return crumbs;
}

void ExpectValidChunking(const std::vector<Crumb>& crumbs, const std::vector<CrumbDatagram>& chunks,
                         std::uint32_t first_seq, std::size_t max_bytes, const std::string& run, int sender) {
  if (crumbs.empty()) {
    EXPECT_TRUE(chunks.empty());
    return;
  }
  ASSERT_FALSE(chunks.empty());
  std::vector<Crumb> joined;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    const CrumbDatagram& d = chunks[i];
    EXPECT_EQ(d.run, run);
    EXPECT_EQ(d.sender, sender);
    EXPECT_EQ(d.seq, static_cast<std::uint32_t>(first_seq + i));
    EXPECT_EQ(d.part, static_cast<int>(i));
    EXPECT_EQ(d.parts, static_cast<int>(chunks.size()));
    EXPECT_FALSE(d.crumbs.empty());
    const std::string text = EncodeDatagram(d);
    EXPECT_LE(text.size(), max_bytes) << "chunk " << i;
    if (max_bytes <= kMaxDatagramBytes) {
      const auto back = DecodeDatagram(text);
      ASSERT_TRUE(back.ok()) << back.error().message;
      EXPECT_EQ(back.value(), d);
    }
    joined.insert(joined.end(), d.crumbs.begin(), d.crumbs.end());
  }
  EXPECT_EQ(joined, crumbs);
}

TEST(ChunkCrumbs, EmptyListGivesNoDatagrams) { EXPECT_TRUE(ChunkCrumbs("r", 1, 0, {}).empty()); }

TEST(ChunkCrumbs, ShortListGivesOneDatagram) {
  const auto crumbs = Trail(3);
  const auto chunks = ChunkCrumbs("run-1", 4, 17, crumbs);
  ASSERT_EQ(chunks.size(), 1u);
  EXPECT_EQ(chunks[0].seq, 17u);
  EXPECT_EQ(chunks[0].part, 0);
  EXPECT_EQ(chunks[0].parts, 1);
  EXPECT_EQ(chunks[0].crumbs, crumbs);
}

TEST(ChunkCrumbs, AnyLengthSplitsWithinTheLimit) {
  std::mt19937_64 rng(3);
  for (const std::size_t max_bytes :
       {std::size_t{220}, std::size_t{400}, std::size_t{700}, kMaxDatagramBytes, std::size_t{8192}}) {
    for (const std::size_t n : {1u, 2u, 5u, 11u, 12u, 13u, 50u, 99u, 100u, 101u, 500u, 2000u}) {
      const auto trail = Trail(n, 1000.0);
      ExpectValidChunking(trail, ChunkCrumbs("run-x", 9, 5, trail, max_bytes), 5, max_bytes, "run-x", 9);
      const auto random = RandomCrumbs(n, rng);
      ExpectValidChunking(random, ChunkCrumbs("run-x", 9, 5, random, max_bytes), 5, max_bytes, "run-x", 9);
      if (HasFailure()) return;
    }
  }
}

TEST(ChunkCrumbs, FillsDatagramsWell) {
  std::mt19937_64 rng(4);
  const auto crumbs = RandomCrumbs(5000, rng);
  const auto chunks = ChunkCrumbs("20240513-120000-4f2a", 19, 0, crumbs);
  std::size_t total = 0;
  for (std::size_t i = 0; i + 1 < chunks.size(); ++i) total += EncodeDatagram(chunks[i]).size();
  const double fill = static_cast<double>(total) / static_cast<double>((chunks.size() - 1) * kMaxDatagramBytes);
  EXPECT_GT(fill, 0.9);
}

TEST(ChunkCrumbs, IsDeterministic) {
  std::mt19937_64 rng(5);
  const auto crumbs = RandomCrumbs(777, rng);
  EXPECT_EQ(ChunkCrumbs("r", 2, 40, crumbs), ChunkCrumbs("r", 2, 40, crumbs));
}

TEST(ChunkCrumbs, SeqWrapsLikeUint32) {
  const auto crumbs = Trail(300);
  const std::uint32_t first = std::numeric_limits<std::uint32_t>::max() - 1;
  const auto chunks = ChunkCrumbs("r", 0, first, crumbs);
  ASSERT_GE(chunks.size(), 3u);
  EXPECT_EQ(chunks[0].seq, first);
  EXPECT_EQ(chunks[1].seq, std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(chunks[2].seq, 0u);
}

TEST(ChunkCrumbs, EscapedRunIdsCountTheirEscapes) {
  const std::string run = std::string(200, '"') + "\n\t\\";
  const auto crumbs = Trail(400);
  ExpectValidChunking(crumbs, ChunkCrumbs(run, 1, 0, crumbs), 0, kMaxDatagramBytes, run, 1);
}

TEST(ChunkCrumbs, RefusesALimitThatHoldsNoCrumb) {
  EXPECT_THROW(ChunkCrumbs("r", 1, 0, Trail(1), 50), std::invalid_argument);
  EXPECT_THROW(ChunkCrumbs(std::string(2000, 'r'), 1, 0, Trail(1)), std::invalid_argument);
  EXPECT_NO_THROW(ChunkCrumbs(std::string(2000, 'r'), 1, 0, {}));
}

TEST(EncodeDatagram, ExactForm) {
  CrumbDatagram d;
  d.run = "r1";
  d.sender = 3;
  d.seq = 12;
  d.part = 1;
  d.parts = 2;
  d.crumbs = {{1.5, -2.0, 0.25, 12.3}, {0.0, 0.0, -0.0, 12.4}};
  EXPECT_EQ(EncodeDatagram(d),
            "{\"type\":\"crumbs\",\"v\":1,\"run\":\"r1\",\"sender\":3,\"seq\":12,\"part\":1,\"parts\":2,"
            "\"crumbs\":[[1.5,-2,0.25,12.3],[0,0,-0.0,12.4]]}");
}

TEST(EncodeDatagram, RoundTripsBitForBit) {
  std::mt19937_64 rng(6);
  for (int round = 0; round < 500; ++round) {
    CrumbDatagram d;
    d.run = "run";
    d.sender = static_cast<int>(rng() % 1000);
    d.seq = static_cast<std::uint32_t>(rng());
    d.parts = 1;
    for (int i = 0; i < 10; ++i) {
      double v[4];
      for (double& x : v) {
        do {
          const std::uint64_t bits = rng();
          std::memcpy(&x, &bits, sizeof x);
        } while (!std::isfinite(x));
      }
      d.crumbs.push_back({v[0], v[1], v[2], v[3]});
    }
    const auto back = DecodeDatagram(EncodeDatagram(d));
    ASSERT_TRUE(back.ok()) << back.error().message;
    for (std::size_t i = 0; i < d.crumbs.size(); ++i) {
      ASSERT_EQ(std::memcmp(&back.value().crumbs[i], &d.crumbs[i], sizeof(Crumb)), 0);
    }
  }
}

TEST(DecodeDatagram, IgnoresUnknownFieldsAndOrder) {
  const auto r = DecodeDatagram(
      "{\"crumbs\":[[1,2,3,4]],\"parts\":1,\"part\":0,\"seq\":9,\"sender\":2,\"run\":\"r\",\"v\":1,"
      "\"type\":\"crumbs\",\"hops\":3}");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(IdOf(r.value()), (DatagramId{2, 9}));
  EXPECT_EQ(r.value().crumbs, (std::vector<Crumb>{{1, 2, 3, 4}}));
}

TEST(DecodeDatagram, TypedErrors) {
  const std::string ok_tail = ",\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3,4]]}";
  struct Case {
    std::string text;
    ErrorCode code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"{\"type\":\"crumbs\",\"v\":1" + ok_tail.substr(0, ok_tail.size() - 2) + ",[1,2,3,4]" + std::string(1400, ' ') +
           "]}",
       ErrorCode::kLineTooLong, "datagram: 1"},
      {"{\"type\":\"crumbs\"", ErrorCode::kMalformedJson, "datagram: malformed JSON"},
      {"\xff\xfe", ErrorCode::kMalformedJson, "datagram: malformed JSON"},
      {"[1,2]", ErrorCode::kMalformedJson, "expected a JSON object"},
      {"{\"type\":\"sensor\",\"v\":1" + ok_tail, ErrorCode::kUnknownType, "datagram.type: expected \"crumbs\""},
      {"{\"v\":1" + ok_tail, ErrorCode::kMissingField, "datagram.type: missing field"},
      {"{\"type\":\"crumbs\",\"v\":2" + ok_tail, ErrorCode::kVersionMismatch, "datagram.v: datagram version 2"},
      {"{\"type\":\"crumbs\"" + ok_tail, ErrorCode::kMissingField, "datagram.v: missing field"},
      {"{\"type\":\"crumbs\",\"v\":\"1\"" + ok_tail, ErrorCode::kBadField, "datagram.v: expected an integer"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3,"
       "1e400]]}",
       ErrorCode::kBadField, "datagram.crumbs[0][3]: number is not finite"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3]]}",
       ErrorCode::kBadField, "datagram.crumbs[0]: expected 4 numbers"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[[1,2,3,"
       "null]]}",
       ErrorCode::kBadField, "datagram.crumbs[0][3]: expected a number, got null"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":{}}",
       ErrorCode::kBadField, "datagram.crumbs: expected an array"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":1,\"parts\":1,\"crumbs\":[]}",
       ErrorCode::kBadField, "datagram.part: must be < parts (1), got 1"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":0,\"part\":0,\"parts\":0,\"crumbs\":[]}",
       ErrorCode::kBadField, "datagram.parts: must be >= 1"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":-1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[]}",
       ErrorCode::kBadField, "datagram.sender: must be >= 0"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":\"r\",\"sender\":1,\"seq\":4294967296,\"part\":0,\"parts\":1,\"crumbs\":[]"
       "}",
       ErrorCode::kBadField, "datagram.seq: must be <= 4294967295"},
      {"{\"type\":\"crumbs\",\"v\":1,\"run\":7,\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[]}",
       ErrorCode::kBadField, "datagram.run: expected a string, got number"},
      {"{\"type\":\"crumbs\",\"v\":1,\"sender\":1,\"seq\":0,\"part\":0,\"parts\":1,\"crumbs\":[]}",
       ErrorCode::kMissingField, "datagram.run: missing field"},
  };
  for (const Case& c : cases) {
    const auto r = DecodeDatagram(c.text);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text << "\n -> " << r.error().message;
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << c.text << "\n -> " << r.error().message;
  }
}

TEST(DecodeDatagram, LimitIsInclusive) {
  CrumbDatagram d;
  d.run = "r";
  d.crumbs = {{1, 2, 3, 4}};
  std::string text = EncodeDatagram(d);
  text.insert(text.size() - 1, std::string(kMaxDatagramBytes - text.size(), ' '));
  ASSERT_EQ(text.size(), kMaxDatagramBytes);
  EXPECT_TRUE(DecodeDatagram(text).ok());
  text.insert(1, " ");
  EXPECT_EQ(DecodeDatagram(text).error().code, ErrorCode::kLineTooLong);
}

TEST(DecodeDatagram, GarbageNeverThrows) {
  std::mt19937 rng(8);
  const std::string seed = EncodeDatagram(ChunkCrumbs("run", 3, 7, Trail(20))[0]);
  for (int round = 0; round < 20000; ++round) {
    std::string text = seed;
    for (int e = 0; e < 3; ++e) {
      const std::size_t at = rng() % text.size();
      if (rng() % 2) {
        text[at] = static_cast<char>(rng() & 0xFF);
      } else {
        text.erase(at, 1 + rng() % 4);
      }
      if (text.empty()) break;
    }
    const auto r = DecodeDatagram(text);
    if (r.ok()) {
      const auto again = DecodeDatagram(EncodeDatagram(r.value()));
      ASSERT_TRUE(again.ok());
      ASSERT_EQ(again.value(), r.value());
    }
  }
}

TEST(DatagramId, OrdersBySenderThenSeq) {
  std::vector<DatagramId> ids = {{2, 1}, {1, 9}, {1, 3}, {0, 100}, {2, 0}};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<DatagramId>{{0, 100}, {1, 3}, {1, 9}, {2, 0}, {2, 1}}));
}

TEST(CrumbMac, KeysAreFreshAndSignaturesBindTheKeyAndEveryByte) {
  const std::string a = NewCrumbKey(), b = NewCrumbKey();
  EXPECT_TRUE(IsCrumbKey(a));
  EXPECT_NE(a, b) << "each run draws its own key";
  CrumbDatagram d{"run", 1, 5, 0, 1, {{1.5, 2.5, 0.25, 3.0}}};
  const std::string text = EncodeDatagram(d);
  const std::string sent = SignDatagram(text, a);
  EXPECT_EQ(sent.size(), text.size() + kMacFieldBytes);
  EXPECT_EQ(VerifyDatagram(sent, a), text);
  EXPECT_EQ(DecodeDatagram(sent).value(), d) << "receivers that ignore the mac still read the datagram";
  EXPECT_FALSE(VerifyDatagram(sent, b));
  EXPECT_FALSE(VerifyDatagram(text, a)) << "unsigned";
  for (std::size_t i = 0; i < sent.size(); ++i) {
    std::string changed = sent;
    changed[i] = changed[i] == '0' ? '1' : '0';
    EXPECT_FALSE(VerifyDatagram(changed, a)) << "byte " << i;
  }
  EXPECT_FALSE(VerifyDatagram(sent.substr(0, sent.size() - 1), a));
  EXPECT_THROW(SignDatagram(text, "abc"), std::invalid_argument);
  EXPECT_THROW(SignDatagram("[1]", a), std::invalid_argument);
}

TEST(CrumbMac, SignedChunksStayWithinTheDatagramLimit) {
  std::vector<Crumb> crumbs(500, Crumb{-123.456789012345, 98.7654321098765, -3.14159265358979, 12345.6789012345});
  const std::string key = NewCrumbKey();
  for (const auto& d : ChunkCrumbs("20240513-101500-4f2a", 99999, 4294967000u, crumbs, kMaxUnsignedDatagramBytes))
    EXPECT_LE(SignDatagram(EncodeDatagram(d), key).size(), kMaxDatagramBytes);
}

}  // namespace
}  // namespace arena::protocol
