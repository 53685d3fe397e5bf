// The shared golden examples (protocol/examples/cases.json): the same vectors the Python client's tests read.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "arena/protocol/codec.h"
#include "arena/protocol/crumbs.h"

namespace arena::protocol {
namespace {

using nlohmann::json;

json LoadManifest() {
  std::ifstream in(std::string(ARENA_SOURCE_DIR) + "/protocol/examples/cases.json");
  EXPECT_TRUE(in.good()) << "cannot open protocol/examples/cases.json";
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

std::string BuildLine(const json& c) {
  std::string line = c.at("line").get<std::string>();
  if (c.contains("repeat")) {
    const std::string unit = c["repeat"].at("unit").get<std::string>();
    const std::size_t count = c["repeat"].at("count").get<std::size_t>();
    const std::size_t at = line.find("<REPEAT>");
    EXPECT_NE(at, std::string::npos) << c["name"];
    std::string filler;
    filler.reserve(unit.size() * count);
    for (std::size_t i = 0; i < count; ++i) filler += unit;
    line.replace(at, 8, filler);
  }
  return line;
}

// every key of expected holds that value in actual; null means the key is absent
void ExpectSubset(const json& expected, const json& actual, const std::string& where) {
  ASSERT_TRUE(actual.is_object()) << where;
  for (const auto& [key, want] : expected.items()) {
    const std::string at = where + "." + key;
    if (want.is_null()) {
      EXPECT_FALSE(actual.contains(key)) << at << " should be absent";
    } else if (!actual.contains(key)) {
      ADD_FAILURE() << at << " is missing";
    } else if (want.is_object()) {
      ExpectSubset(want, actual[key], at);
    } else {
      // nlohmann compares numbers by value across integer and float kinds
      EXPECT_EQ(actual[key], want) << at;
    }
  }
}

struct Outcome {
  bool ok = false;
  DecodeError error;
  std::string reencoded;  // the canonical encoding of the decoded message
  bool reencoded_decodes_equal = false;
  std::string type;  // message type of a successful decode
};

Outcome DecodeCase(const std::string& direction, const std::string& line) {
  Outcome o;
  if (direction == "client") {
    auto r = DecodeClient(line);
    o.ok = r.ok();
    if (!o.ok) {
      o.error = r.error();
      return o;
    }
    o.reencoded = Encode(r.value());
    auto again = DecodeClient(o.reencoded);
    o.reencoded_decodes_equal = again.ok() && again.value() == r.value();
  } else if (direction == "server") {
    auto r = DecodeServer(line);
    o.ok = r.ok();
    if (!o.ok) {
      o.error = r.error();
      return o;
    }
    o.reencoded = Encode(r.value());
    auto again = DecodeServer(o.reencoded);
    o.reencoded_decodes_equal = again.ok() && again.value() == r.value();
  } else {
    auto r = DecodeDatagram(line);
    o.ok = r.ok();
    if (!o.ok) {
      o.error = r.error();
      return o;
    }
    o.reencoded = EncodeDatagram(r.value());
    auto again = DecodeDatagram(o.reencoded);
    o.reencoded_decodes_equal = again.ok() && again.value() == r.value();
  }
  o.type = json::parse(o.reencoded).at("type").get<std::string>();
  return o;
}

TEST(Golden, EveryCase) {
  const json manifest = LoadManifest();
  ASSERT_EQ(manifest.at("format"), 1);
  ASSERT_EQ(manifest.at("protocol"), std::string(kVersion));
  const json& cases = manifest.at("cases");
  ASSERT_GT(cases.size(), 50u);

  std::set<std::string> names;
  std::set<std::string> valid_types;
  std::set<std::string> error_codes;
  for (const json& c : cases) {
    const std::string name = c.at("name").get<std::string>();
    SCOPED_TRACE(name);
    EXPECT_TRUE(names.insert(name).second) << "duplicate case name";
    const std::string direction = c.at("direction").get<std::string>();
    ASSERT_TRUE(direction == "client" || direction == "server" || direction == "datagram");
    const std::string line = BuildLine(c);
    if (c.contains("length")) {
      EXPECT_EQ(line.size(), c["length"].get<std::size_t>());
    }

    if (c.contains("key")) {
      // section 9: the mac verifies under the run's key exactly when the case says so
      const std::string key = c["key"].get<std::string>();
      const auto verified = VerifyDatagram(line, key);
      EXPECT_EQ(verified.has_value(), c.at("authentic").get<bool>());
      if (c.contains("signs")) {
        EXPECT_EQ(SignDatagram(c["signs"].get<std::string>(), key), line);
        EXPECT_EQ(verified.value_or(""), c["signs"].get<std::string>());
      }
    }

    const std::string expect = c.at("expect").get<std::string>();
    const Outcome o = DecodeCase(direction, line);
    if (expect == "ok") {
      ASSERT_TRUE(o.ok) << ToString(o.error.code) << ": " << o.error.message;
      EXPECT_TRUE(o.reencoded_decodes_equal) << o.reencoded;
      valid_types.insert(direction + ":" + o.type);
      if (c.contains("decoded")) ExpectSubset(c["decoded"], json::parse(o.reencoded), name);
    } else {
      ASSERT_TRUE(FromString<ErrorCode>(expect).has_value()) << "unknown code in manifest: " << expect;
      ASSERT_FALSE(o.ok) << "decoded although " << expect << " was expected";
      EXPECT_EQ(std::string(ToString(o.error.code)), expect) << o.error.message;
      if (c.contains("field")) {
        EXPECT_NE(o.error.message.find(c["field"].get<std::string>()), std::string::npos) << o.error.message;
      }
      error_codes.insert(direction + ":" + expect);
    }
  }

  // the manifest covers every message type valid, and every code a decoder can return
  for (const char* t :
       {"server:hello", "server:welcome", "server:sensor", "server:error", "server:datagrams", "server:end",
        "client:join", "client:demand", "client:fetch", "client:report", "client:bye", "datagram:crumbs"}) {
    EXPECT_TRUE(valid_types.count(t)) << "no valid case for " << t;
  }
  for (const char* e : {"client:malformed_json", "client:unknown_type", "client:missing_field", "client:bad_field",
                        "client:line_too_long", "client:version_mismatch", "server:malformed_json",
                        "server:unknown_type", "server:missing_field", "server:bad_field", "server:version_mismatch",
                        "datagram:malformed_json", "datagram:unknown_type", "datagram:missing_field",
                        "datagram:bad_field", "datagram:line_too_long", "datagram:version_mismatch"}) {
    EXPECT_TRUE(error_codes.count(e)) << "no invalid case for " << e;
  }
}

// the worked examples in PROTOCOL.md are literal lines; each one must decode
TEST(Golden, WorkedExamplesInTheSpecDecode) {
  std::ifstream in(std::string(ARENA_SOURCE_DIR) + "/protocol/PROTOCOL.md");
  ASSERT_TRUE(in.good());
  std::string row;
  int checked = 0;
  int refusals_matched = 0;
  std::optional<DecodeError> refusal;  // the decoder's verdict on the last "X:" row
  while (std::getline(in, row)) {
    // example lines are written "S: {...}", "C: {...}", "U: {...}" or "X: {..." inside code blocks
    if (row.size() < 4 || row[1] != ':' || row[2] != ' ' || row[3] != '{') continue;
    const std::string line = row.substr(3);
    SCOPED_TRACE(row);
    if (row[0] == 'S') {
      auto r = DecodeServer(line);
      ASSERT_TRUE(r.ok()) << r.error().message;
      // an error shown right after a refused line is exactly what the decoder says about it
      if (refusal && std::holds_alternative<Error>(r.value())) {
        const Error& e = std::get<Error>(r.value());
        EXPECT_EQ(e.code, refusal->code);
        EXPECT_EQ(e.message, refusal->message);
        ++refusals_matched;
      }
    } else if (row[0] == 'C') {
      auto r = DecodeClient(line);
      EXPECT_TRUE(r.ok()) << r.error().message;
    } else if (row[0] == 'U') {
      auto r = DecodeDatagram(line);
      EXPECT_TRUE(r.ok()) << r.error().message;
    } else if (row[0] == 'X') {
      auto r = DecodeClient(line);
      ASSERT_FALSE(r.ok()) << "the spec shows this line refused";
      refusal = r.error();
      ++checked;
      continue;
    } else {
      continue;
    }
    refusal.reset();
    ++checked;
  }
  EXPECT_GE(refusals_matched, 5);
  EXPECT_GT(checked, 20);
}

}  // namespace
}  // namespace arena::protocol
