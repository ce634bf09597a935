#include <gtest/gtest.h>

#include "config/toml_reader.h"

namespace deckhand {
namespace {

std::string error_of(const std::string& text, void (*read)(TableReader&)) {
  try {
    TomlDocument doc = TomlDocument::parse(text, "test.toml");
    TableReader r = doc.root();
    read(r);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TomlReader, ParseErrorNamesFileLineAndColumn) {
  const std::string e = error_of("a = 1\nb = = 2\n", [](TableReader&) {});
  EXPECT_EQ(e.rfind("test.toml:2:", 0), 0u) << e;
  EXPECT_NE(e.find("parse error"), std::string::npos);
}

TEST(TomlReader, UnknownKeyIsAnErrorWithItsPosition) {
  const std::string e = error_of("[ekf]\ngain = 1.0\ngian = 2.0\n", [](TableReader& r) {
    TableReader t = r.table("ekf");
    t.number("gain", 0, 10);
    t.finish();
  });
  EXPECT_EQ(e.rfind("test.toml:3:1: ekf.gian: unknown key", 0), 0u) << e;
}

TEST(TomlReader, RangeAndTypeErrorsNameTheKey) {
  EXPECT_NE(error_of("rate_hz = 5000\n", [](TableReader& r) { r.number("rate_hz", 1, 1000); })
                .find("test.toml:1:11: rate_hz: 5000 is out of range [1, 1000]"),
            std::string::npos);
  EXPECT_NE(error_of("rate_hz = \"fast\"\n", [](TableReader& r) { r.number("rate_hz", 1, 10); })
                .find("rate_hz: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("n = 1.5\n", [](TableReader& r) { r.integer("n", 0, 9); })
                .find("n: expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of("x = 1\n", [](TableReader& r) { r.number("missing_m", 0, 1); })
                .find("missing_m: missing"),
            std::string::npos);
  EXPECT_NE(error_of("mode = \"hoover\"\n",
                     [](TableReader& r) {
                       r.choice("mode", {"hover", "land"});
                     })
                .find("\"hoover\" is not one of \"hover\", \"land\""),
            std::string::npos);
}

TEST(TomlReader, ArrayElementErrorsNameTheIndex) {
  const std::string e =
      error_of("p = [0.1, 9.0]\n", [](TableReader& r) { r.numbers("p", 2, 2, -1, 1); });
  EXPECT_NE(e.find("p[1]: 9 is out of range"), std::string::npos) << e;
}

TEST(TomlReader, NestedTablesAndArraysOfTables) {
  TomlDocument doc = TomlDocument::parse("[a.b]\nx = 1\n[[w]]\nn = 1\n[[w]]\nn = 2\n", "t.toml");
  TableReader r = doc.root();
  TableReader ab = r.table("a").table("b");
  EXPECT_EQ(ab.integer("x", 0, 5), 1);
  auto ws = r.tables("w");
  ASSERT_EQ(ws.size(), 2u);
  EXPECT_EQ(ws[1].integer("n", 0, 5), 2);
  EXPECT_EQ(ws[1].full_key("n"), "w[1].n");
}

TEST(TomlReader, OptionalValuesFallBack) {
  TomlDocument doc = TomlDocument::parse("y = 2\n", "t.toml");
  TableReader r = doc.root();
  EXPECT_EQ(r.number_or("x", 3.5, 0, 10), 3.5);
  EXPECT_EQ(r.number_or("y", 3.5, 0, 10), 2.0);
  EXPECT_FALSE(r.optional_table("nope").has_value());
  r.finish();
}

}  // namespace
}  // namespace deckhand
