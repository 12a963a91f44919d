#include "solver/core/json_cursor.h"

#include <gtest/gtest.h>

namespace hv {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseJsonText(text, "doc.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonCursorTest, SyntaxErrorNamesLineAndColumn) {
  const std::string e = ErrorOf("{\n  \"a\": 1,\n  \"b\": ]\n}");
  EXPECT_EQ(e.rfind("doc.json: (document): not valid JSON (line 3, column 8):", 0), 0u) << e;
}

TEST(JsonCursorTest, OverflowingNumberIsReportedAtItsPath) {
  EXPECT_EQ(ErrorOf(R"({"a": {"b": [1, 2, 1e400]}})"),
            "doc.json: /a/b/2: must be a finite number, got 1e400");
}

TEST(JsonCursorTest, DuplicateKeyIsAnError) {
  EXPECT_EQ(ErrorOf(R"({"a": {"x": 1, "x": 2}})"), "doc.json: /a/x: duplicate key \"x\"");
}

TEST(JsonCursorTest, PointerTokensAreEscaped) {
  EXPECT_EQ(JsonPointerToken("a/b~c"), "a~1b~0c");
  EXPECT_EQ(ErrorOf(R"({"a/b": {"x": 1, "x": 2}})"), "doc.json: /a~1b/x: duplicate key \"x\"");
}

TEST(JsonCursorTest, AccessorsNameThePathAndTheRule) {
  const auto doc = ParseJsonText(R"({"n": "abc", "v": [1, 2], "i": 1.5, "p": -2})", "doc.json");
  const JsonCursor root(doc, "doc.json");
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message([&] { root.Member("missing"); }), "doc.json: /missing: is required");
  EXPECT_EQ(message([&] { root.Member("n").Number(); }),
            "doc.json: /n: must be a number, got a string");
  EXPECT_EQ(message([&] { root.Member("v").Vector3(); }),
            "doc.json: /v: must have exactly 3 elements, got 2");
  EXPECT_EQ(message([&] { root.Member("i").Integer(); }),
            "doc.json: /i: must be an integer, got a number 1.5");
  EXPECT_EQ(message([&] { root.Member("p").NumberAtLeast(0.0, false); }),
            "doc.json: /p: must be > 0, got -2");
  EXPECT_EQ(root.Member("v").Vector2(), Eigen::Vector2d(1, 2));
}

TEST(JsonCursorTest, UnknownKeysBecomeWarnings) {
  const auto doc = ParseJsonText(R"({"known": 1, "typo": 2})", "doc.json");
  std::vector<std::string> warnings;
  JsonCursor(doc, "doc.json").CollectUnknownKeys({"known"}, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "doc.json: /typo: unknown field, ignored");
}

TEST(JsonCursorTest, MissingFileIsAFormatError) {
  EXPECT_THROW(ReadTextFile("/nonexistent/scene.json"), FormatError);
}

}  // namespace
}  // namespace hv
