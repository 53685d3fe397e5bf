// LineFramer: a TCP byte stream in, lines and over-long-line events out, in stream order.
#include "arena/protocol/framer.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace arena::protocol {
namespace {

using Kind = FramerEvent::Kind;

std::vector<FramerEvent> Drain(LineFramer& framer) {
  std::vector<FramerEvent> events;
  while (auto e = framer.Pop()) events.push_back(std::move(*e));
  return events;
}

FramerEvent Line(std::string text) { return {Kind::kLine, std::move(text)}; }
FramerEvent TooLong() { return {Kind::kLineTooLong, {}}; }

TEST(LineFramer, ManyLinesInOneFeed) {
  LineFramer f;
  f.Feed("{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n");
  EXPECT_EQ(f.pending(), 3u);
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("{\"a\":1}"), Line("{\"b\":2}"), Line("{\"c\":3}")}));
  EXPECT_FALSE(f.Pop().has_value());
}

TEST(LineFramer, LineSplitAcrossFeeds) {
  LineFramer f;
  f.Feed("{\"type\":");
  EXPECT_FALSE(f.Pop().has_value());
  EXPECT_EQ(f.buffered_bytes(), 8u);
  f.Feed("\"bye\"");
  EXPECT_FALSE(f.Pop().has_value());
  f.Feed("}\n{\"ty");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("{\"type\":\"bye\"}")}));
  f.Feed("pe\":1}\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("{\"type\":1}")}));
  EXPECT_EQ(f.buffered_bytes(), 0u);
}

TEST(LineFramer, CarriageReturnLineFeed) {
  LineFramer f;
  f.Feed("a\r\nb\r");
  f.Feed("\nc\rd\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("a"), Line("b"), Line("c\rd")}));
}

TEST(LineFramer, SkipsEmptyLines) {
  LineFramer f;
  f.Feed("\n\r\n\na\n\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("a")}));
}

TEST(LineFramer, ByteByByteEqualsAllAtOnce) {
  const std::string stream = "one\ntwo\r\n\nthree\n" + std::string(50, 'x') + "\nfour\n";
  LineFramer whole(20);
  whole.Feed(stream);
  LineFramer bytes(20);
  for (const char c : stream) bytes.Feed(std::string_view(&c, 1));
  const auto expected = std::vector<FramerEvent>{Line("one"), Line("two"), Line("three"), TooLong(), Line("four")};
  EXPECT_EQ(Drain(whole), expected);
  EXPECT_EQ(Drain(bytes), expected);
}

TEST(LineFramer, RandomSplitsGiveTheSameEvents) {
  std::mt19937 rng(11);
  std::string stream;
  std::vector<FramerEvent> expected;
  for (int i = 0; i < 300; ++i) {
    const std::size_t len = rng() % 40;
    std::string line;
    for (std::size_t k = 0; k < len; ++k) line += static_cast<char>('a' + rng() % 26);
    stream += line + (rng() % 3 == 0 ? "\r\n" : "\n");
    if (len > 32) {
      expected.push_back(TooLong());
    } else if (len > 0) {
      expected.push_back(Line(line));
    }
  }
  for (int round = 0; round < 50; ++round) {
    LineFramer f(32);
    std::vector<FramerEvent> got;
    std::size_t at = 0;
    while (at < stream.size()) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 70, stream.size() - at);
      f.Feed(std::string_view(stream).substr(at, n));
      at += n;
      // popping between feeds must not change anything
      if (rng() % 2) {
        for (auto& e : Drain(f)) got.push_back(std::move(e));
      }
    }
    for (auto& e : Drain(f)) got.push_back(std::move(e));
    ASSERT_EQ(got, expected) << "round " << round;
  }
}

TEST(LineFramer, TooLongIsReportedOnceThenResyncs) {
  LineFramer f(10);
  f.Feed("ok\n0123456789ABC");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("ok"), TooLong()}));
  EXPECT_TRUE(f.discarding());
  EXPECT_EQ(f.buffered_bytes(), 0u);
  // more of the same line: discarded silently, nothing buffered
  f.Feed(std::string(100000, 'z'));
  EXPECT_FALSE(f.Pop().has_value());
  EXPECT_EQ(f.buffered_bytes(), 0u);
  f.Feed("zzz\nnext\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("next")}));
  EXPECT_FALSE(f.discarding());
  EXPECT_EQ(f.lines_too_long(), 1u);
}

TEST(LineFramer, TooLongInsideOneFeed) {
  LineFramer f(4);
  f.Feed("abcd\nabcde\nxy\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("abcd"), TooLong(), Line("xy")}));
}

TEST(LineFramer, LimitExcludesTheTerminator) {
  LineFramer f(4);
  // exactly the limit, with either terminator, in one piece or split before the '\n'
  f.Feed("abcd\r\n");
  f.Feed("abcd\r");
  f.Feed("\n");
  f.Feed("abcd");
  f.Feed("\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("abcd"), Line("abcd"), Line("abcd")}));
  // one over: "abcde" held as a partial line is certain to be too long
  f.Feed("abcde");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{TooLong()}));
  f.Feed("\n");
  // "abcd\r" then "x": the '\r' was not a terminator after all
  f.Feed("abcd\r");
  EXPECT_FALSE(f.Pop().has_value());
  f.Feed("x");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{TooLong()}));
  f.Feed("\nok\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("ok")}));
}

TEST(LineFramer, DefaultLimitIsTheProtocolLimit) {
  LineFramer f;
  std::string line(kMaxLineBytes, 'a');
  f.Feed(line + "\n");
  f.Feed(line + "a\n");
  const auto events = Drain(f);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, Kind::kLine);
  EXPECT_EQ(events[0].line.size(), kMaxLineBytes);
  EXPECT_EQ(events[1].kind, Kind::kLineTooLong);
}

TEST(LineFramer, BufferStaysBounded) {
  LineFramer f(100);
  for (int i = 0; i < 1000; ++i) {
    f.Feed(std::string(37, 'q'));
    ASSERT_LE(f.buffered_bytes(), 101u);
  }
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{TooLong()}));
}

TEST(LineFramer, ResetForgetsEverything) {
  LineFramer f(4);
  f.Feed("ab\nabcdefg");
  f.Reset();
  EXPECT_EQ(f.pending(), 0u);
  EXPECT_FALSE(f.discarding());
  f.Feed("cd\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line("cd")}));
}

TEST(LineFramer, KeepsBinaryBytes) {
  LineFramer f;
  const std::string odd("\x00\xff\x01", 3);
  f.Feed(odd + "\n");
  EXPECT_EQ(Drain(f), (std::vector<FramerEvent>{Line(odd)}));
}

}  // namespace
}  // namespace arena::protocol
