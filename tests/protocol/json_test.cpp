// The internal JSON layer: the parser (nlohmann's, with the protocol's rules) against plain nlohmann, and the writer.
#include "json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace arena::protocol::detail {
namespace {

bool Parses(std::string_view text) {
  Json out;
  return !ParseJson(text, out).has_value();
}

Json MustParse(std::string_view text) {
  Json out;
  auto error = ParseJson(text, out);
  EXPECT_FALSE(error.has_value()) << text << ": " << (error ? error->what : "");
  return out;
}

TEST(JsonParse, AcceptsWhatNlohmannAccepts) {
  const char* kValid[] = {"{}",
                          "[]",
                          " {\"a\" : [1, 2.5, -3e2, true, false, null, \"x\"]} ",
                          "0",
                          "-0",
                          "1E+2",
                          "1e-2",
                          "\"\\u00e9\\ud83d\\ude00\\n\\t\\\\\\\"\\/\\b\\f\\r\"",
                          "[[[[]]]]",
                          "{\"a\":{\"b\":{}}}",
                          "\"\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80\"",
                          "18446744073709551615",
                          "-9223372036854775808",
                          "123456789012345678901234567890",
                          "1.7976931348623157e308",
                          "5e-324",
                          "\t\r\n[1]\n"};
  for (const char* text : kValid) {
    const Json ours = MustParse(text);
    const Json theirs = Json::parse(text);
    EXPECT_EQ(ours, theirs) << text;
  }
}

TEST(JsonParse, RejectsWhatNlohmannRejects) {
  const char* kInvalid[] = {"",
                            " ",
                            "{",
                            "}",
                            "[1,]",
                            "{\"a\":1,}",
                            "{\"a\" 1}",
                            "{a:1}",
                            "[01]",
                            "[1.]",
                            "[.5]",
                            "[-]",
                            "[1e]",
                            "[+1]",
                            "nul",
                            "tru",
                            "[NaN]",
                            "[Infinity]",
                            "'x'",
                            "\"abc",
                            "\"\\x\"",
                            "\"\\u12\"",
                            "\"\\ud800\"",
                            "\"\\udc00\"",
                            "\"\x01\"",
                            "\"\xff\"",
                            "\"\xc0\xaf\"",
                            "\"\xed\xa0\x80\"",
                            "\"\xf4\x90\x80\x80\"",
                            "[1] [2]",
                            "{} x",
                            "[1 2]",
                            "{\"a\":1 \"b\":2}",
                            "//c\n{}",
                            "\"\xe2\x82\""};
  for (const char* text : kInvalid) {
    EXPECT_FALSE(Parses(text)) << text;
    EXPECT_FALSE(Json::accept(text)) << "oracle disagrees on " << text;
  }
}

// where an overflowing number was, or "(parsed)" when the text parses
std::string OverflowPath(std::string_view text) {
  Json out;
  const auto error = ParseJson(text, out);
  if (!error) return "(parsed)";
  return error->overflow_path ? *error->overflow_path : "(other error: " + error->what + ")";
}

TEST(JsonParse, OverflowingNumbersSayWhereUnderflowIsZero) {
  EXPECT_EQ(OverflowPath("1e400"), "");
  EXPECT_EQ(OverflowPath("-1e400"), "");
  EXPECT_EQ(OverflowPath("123456789e999999999999"), "");
  EXPECT_EQ(OverflowPath(std::string(400, '9')), "");
  EXPECT_EQ(OverflowPath("{\"a\":[1,{\"b\":-1e400}]}"), "a[1].b");
  EXPECT_EQ(OverflowPath("[[0],[1,2,1e999]]"), "[1][2]");
  const double tiny = MustParse("1e-400").get<double>();
  EXPECT_EQ(tiny, 0.0);
  EXPECT_FALSE(std::signbit(tiny));
  EXPECT_TRUE(std::signbit(MustParse("-1e-400").get<double>()));
  EXPECT_EQ(MustParse("0.000000000000001e-400").get<double>(), 0.0);
  EXPECT_EQ(MustParse("0e999999").get<double>(), 0.0);
}

TEST(JsonParse, NegativeZeroKeepsItsSign) {
  const Json z = MustParse("-0");
  ASSERT_TRUE(z.is_number_float());
  EXPECT_TRUE(std::signbit(z.get<double>()));
}

TEST(JsonParse, IntegersKeepTheirKind) {
  EXPECT_TRUE(MustParse("5").is_number_unsigned());
  EXPECT_TRUE(MustParse("-5").is_number_integer());
  EXPECT_TRUE(MustParse("5.0").is_number_float());
  EXPECT_TRUE(MustParse("18446744073709551616").is_number_float());
}

TEST(JsonParse, DepthIsBounded) {
  std::string ok = std::string(kMaxDepth, '[') + std::string(kMaxDepth, ']');
  EXPECT_TRUE(Parses(ok));
  std::string deep = std::string(kMaxDepth + 1, '[') + std::string(kMaxDepth + 1, ']');
  EXPECT_FALSE(Parses(deep));
  // far deeper than the stack could take if the depth were not checked
  std::string abyss(1 << 20, '[');
  EXPECT_FALSE(Parses(abyss));
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  EXPECT_FALSE(Parses(objects));
}

TEST(JsonParse, ErrorsSayWhere) {
  Json out;
  auto error = ParseJson("{\"a\":1,}", out);
  ASSERT_TRUE(error);
  EXPECT_EQ(error->byte, 7u);
  EXPECT_FALSE(error->what.empty());
}

TEST(JsonParse, RepeatedKeysLastWins) { EXPECT_EQ(MustParse("{\"a\":1,\"a\":2}")["a"], 2); }

TEST(JsonParse, RandomBytesNeverCrashAndAgreeWithOracle) {
  std::mt19937 rng(1234);
  const std::string alphabet = "{}[]\":,.-+eE0123456789 tfnrulase\\u\x01\xc3\xa9\xff";
  for (int round = 0; round < 20000; ++round) {
    std::string text;
    const int n = static_cast<int>(rng() % 24);
    for (int i = 0; i < n; ++i) text += alphabet[rng() % alphabet.size()];
    Json ours;
    const bool ok = !ParseJson(text, ours).has_value();
    // overflowing numbers: compared in OverflowingNumbersSayWhereUnderflowIsZero
    bool theirs_ok = false;
    try {
      const Json theirs = Json::parse(text);
      theirs_ok = true;
      EXPECT_EQ(ours, theirs) << text;
    } catch (const Json::out_of_range&) {
      continue;
    } catch (const Json::parse_error&) {
      theirs_ok = false;
    }
    EXPECT_EQ(ok, theirs_ok) << "disagreement on: " << text;
  }
}

TEST(JsonParse, NumbersAgreeWithOracleBitForBit) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 20000; ++i) {
    std::uint64_t bits = rng();
    double d = 0;
    std::memcpy(&d, &bits, sizeof d);
    if (!std::isfinite(d)) continue;
    std::string text;
    AppendDouble(text, d);
    const Json ours = MustParse(text);
    const double back = ours.get<double>();
    EXPECT_EQ(std::memcmp(&back, &d, sizeof d), 0) << text;
    EXPECT_EQ(back, Json::parse(text).get<double>()) << text;
  }
}

TEST(JsonWrite, DoublesRoundTripExactly) {
  const double kValues[] = {0.1,
                            -0.0,
                            0.0,
                            1.0,
                            -1.5,
                            1e21,
                            1e-7,
                            3.141592653589793,
                            5e-324,
                            std::numeric_limits<double>::max(),
                            123456789012345680000.0,
                            0.30000000000000004};
  for (const double d : kValues) {
    std::string s;
    AppendDouble(s, d);
    const double back = MustParse(s).get<double>();
    EXPECT_EQ(std::memcmp(&back, &d, sizeof d), 0) << s;
    EXPECT_EQ(back, Json::parse(s).get<double>()) << s;
  }
  std::string s;
  AppendDouble(s, 0.1);
  EXPECT_EQ(s, "0.1");
  s.clear();
  AppendDouble(s, -0.0);
  EXPECT_EQ(s, "-0.0");
  s.clear();
  AppendDouble(s, 2.0);
  EXPECT_EQ(s, "2");
}

TEST(JsonWrite, NonFiniteBecomesNull) {
  std::string s;
  AppendDouble(s, std::nan(""));
  s += ',';
  AppendDouble(s, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(s, "null,null");
}

TEST(JsonWrite, StringsEscapeAndRepairUtf8) {
  std::string s;
  AppendString(s, std::string("a\"b\\c\n\t\x01\x7f\xc3\xa9", 11));
  EXPECT_EQ(s, "\"a\\\"b\\\\c\\n\\t\\u0001\x7f\xc3\xa9\"");
  EXPECT_EQ(MustParse(s).get<std::string>(), std::string("a\"b\\c\n\t\x01\x7f\xc3\xa9", 11));

  s.clear();
  AppendString(s, "bad\xff\xc3");
  EXPECT_EQ(s, "\"bad\xEF\xBF\xBD\xEF\xBF\xBD\"");
  EXPECT_TRUE(Json::accept(s));

  s.clear();
  AppendString(s, std::string("nul\0x", 5));
  EXPECT_EQ(s, "\"nul\\u0000x\"");
}

TEST(JsonWrite, RandomStringsAlwaysGiveValidJson) {
  std::mt19937 rng(7);
  for (int round = 0; round < 5000; ++round) {
    std::string raw;
    const int n = static_cast<int>(rng() % 16);
    for (int i = 0; i < n; ++i) raw += static_cast<char>(rng() & 0xFF);
    std::string s;
    AppendString(s, raw);
    ASSERT_TRUE(Json::accept(s)) << s;
    ASSERT_TRUE(Parses(s));
    // valid UTF-8 input comes back unchanged (nlohmann's strict writer is the oracle for valid)
    bool valid = true;
    try {
      (void)Json(raw).dump();
    } catch (const Json::type_error&) {
      valid = false;
    }
    if (valid) {
      EXPECT_EQ(MustParse(s).get<std::string>(), raw);
    }
  }
}

TEST(JsonRead, PathsRenderLikeFieldNames) {
  const Path root{nullptr, "demand", 0, false};
  const Path crumbs = root.Field("crumbs");
  const Path item = crumbs.Index(2);
  const Path inner = item.Field("crumbs");
  const Path crumb = inner.Index(5);
  EXPECT_EQ(crumb.Index(1).Render(), "demand.crumbs[2].crumbs[5][1]");
}

TEST(JsonRead, IntegersAcceptIntegralFloatsOnly) {
  const Path p{nullptr, "x", 0, false};
  EXPECT_EQ(ReadInt(MustParse("3"), p, 0, 10), 3);
  EXPECT_EQ(ReadInt(MustParse("3.0"), p, 0, 10), 3);
  EXPECT_EQ(ReadInt(MustParse("3e0"), p, 0, 10), 3);
  EXPECT_EQ(ReadInt(MustParse("-0"), p, 0, 10), 0);
  EXPECT_THROW(ReadInt(MustParse("3.5"), p, 0, 10), Failure);
  EXPECT_THROW(ReadInt(MustParse("11"), p, 0, 10), Failure);
  EXPECT_THROW(ReadInt(MustParse("-1"), p, 0, 10), Failure);
  EXPECT_THROW(ReadInt(Json(std::numeric_limits<double>::infinity()), p, 0, 10), Failure);
  EXPECT_THROW(ReadInt(MustParse("18446744073709551615"), p, 0, INT64_MAX), Failure);
  EXPECT_THROW(ReadInt(MustParse("9.3e18"), p, INT64_MIN, INT64_MAX), Failure);
  EXPECT_THROW(ReadInt(MustParse("\"3\""), p, 0, 10), Failure);
  try {
    ReadInt(MustParse("true"), p.Field("robot"), 0, 10);
    FAIL();
  } catch (const Failure& f) {
    EXPECT_EQ(f.code, ErrorCode::kBadField);
    EXPECT_EQ(f.message, "x.robot: expected an integer, got boolean");
  }
}

}  // namespace
}  // namespace arena::protocol::detail
