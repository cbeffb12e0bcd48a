// Tests of the strict YAML reader: values, and the exact "file:line: field: problem" of every kind of error.
#include "common/io/yaml_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::ErrorOf;

bool IsOneLine(const std::string& s) { return s.find('\n') == std::string::npos && s.find('\r') == std::string::npos; }

// Asserts that `message` is one line starting with `prefix`.
void ExpectError(const std::string& message, const std::string& prefix) {
  EXPECT_TRUE(IsOneLine(message)) << message;
  EXPECT_EQ(message.substr(0, prefix.size()), prefix) << message;
}

constexpr const char* kText =
    "name: studio\n"          // 1
    "count: 3\n"              // 2
    "ratio: 0.25\n"           // 3
    "camera:\n"               // 4
    "  model: pinhole\n"      // 5
    "  size: [1920, 1080]\n"  // 6
    "list:\n"                 // 7
    "  - a: 1\n"              // 8
    "  - a: 2\n"              // 9
    "    b: x\n"              // 10
    "empty:\n";               // 11

TEST(YamlReaderTest, ReadsValuesOfEveryType) {
  const YamlDocument doc = YamlDocument::FromText(kText, "t.yaml");
  const YamlNode root = doc.Root();
  EXPECT_EQ(root.Required("name").AsString(), "studio");
  EXPECT_EQ(root.Required("count").AsInt(), 3);
  EXPECT_EQ(root.Required("ratio").AsDouble(), 0.25);
  EXPECT_EQ(root.Required("camera").Required("size").AsDoubles(2), (std::vector<double>{1920, 1080}));
  EXPECT_EQ(root.Required("camera").Required("model").path(), "camera.model");
  EXPECT_EQ(root.Required("camera").Required("model").line(), 5);
  const std::vector<YamlNode> list = root.Required("list").Elements(2);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].path(), "list[1]");
  EXPECT_EQ(list[1].line(), 9);
  EXPECT_EQ(list[1].Required("b").line(), 10);
  EXPECT_FALSE(root.Optional("empty").has_value());  // "key:" with nothing is absent
  EXPECT_FALSE(root.Optional("nope").has_value());
  EXPECT_EQ(root.OptionalDouble("nope", 7.5), 7.5);
}

TEST(YamlReaderTest, NumbersReadExactlyAndStrictly) {
  const YamlDocument doc = YamlDocument::FromText(
      "a: 0.1\nb: -1e-300\nc: +4\nd: 1.5x\ne: .nan\nf: 2.5\ng: 1e999\nh: 3000000000\ni: \"7\"\n", "n.yaml");
  const YamlNode r = doc.Root();
  EXPECT_EQ(r.Required("a").AsDouble(), 0.1);  // correctly rounded, bit for bit
  EXPECT_EQ(r.Required("b").AsDouble(), -1e-300);
  EXPECT_EQ(r.Required("c").AsInt(), 4);
  EXPECT_EQ(r.Required("i").AsInt(), 7);  // a quoted number is accepted
  EXPECT_EQ(ErrorOf([&] { r.Required("d").AsDouble(); }), "n.yaml:4: d: expected a number, got '1.5x'");
  EXPECT_EQ(ErrorOf([&] { r.Required("e").AsDouble(); }), "n.yaml:5: e: expected a finite number, got '.nan'");
  EXPECT_EQ(ErrorOf([&] { r.Required("f").AsInt(); }), "n.yaml:6: f: expected an integer, got '2.5'");
  EXPECT_EQ(ErrorOf([&] { r.Required("g").AsDouble(); }), "n.yaml:7: g: number out of range: '1e999'");
  EXPECT_EQ(ErrorOf([&] { r.Required("h").AsInt(); }), "n.yaml:8: h: integer out of range: '3000000000'");
}

TEST(YamlReaderTest, WrongTypeNamesWhatWasFound) {
  const YamlDocument doc = YamlDocument::FromText(kText, "t.yaml");
  const YamlNode root = doc.Root();
  EXPECT_EQ(ErrorOf([&] { root.Required("name").AsDouble(); }), "t.yaml:1: name: expected a number, got 'studio'");
  EXPECT_EQ(ErrorOf([&] { root.Required("camera").AsDouble(); }), "t.yaml:4: camera: expected a number, got a map");
  EXPECT_EQ(ErrorOf([&] { root.Required("list").AsString(); }),
            "t.yaml:7: list: expected a text value, got a sequence");
  EXPECT_EQ(ErrorOf([&] { root.Required("name").Elements(); }), "t.yaml:1: name: expected a sequence, got 'studio'");
  EXPECT_EQ(ErrorOf([&] { root.Required("name").CheckKeys({"x"}); }),
            "t.yaml:1: name: expected a map of fields, got 'studio'");
}

TEST(YamlReaderTest, MissingFieldPointsAtTheParentMap) {
  const YamlDocument doc = YamlDocument::FromText(kText, "t.yaml");
  const YamlNode root = doc.Root();
  EXPECT_EQ(ErrorOf([&] { root.Required("camera").Required("fx"); }),
            "t.yaml:4: camera.fx: missing required field 'fx'");
  EXPECT_EQ(ErrorOf([&] { root.Required("list").Elements()[0].Required("b"); }),
            "t.yaml:8: list[0].b: missing required field 'b'");
  EXPECT_EQ(ErrorOf([&] { root.Required("empty"); }), "t.yaml:11: empty: required field 'empty' has no value");
}

TEST(YamlReaderTest, UnknownKeySuggestsTheClosestKnownOne) {
  const YamlDocument doc = YamlDocument::FromText("camera:\n  model: x\n  focal_lenght: 3\n", "k.yaml");
  const std::string message = ErrorOf([&] {
    doc.Root().Required("camera").CheckKeys({"model", "focal_length", "size"});
  });
  EXPECT_EQ(message,
            "k.yaml:3: camera.focal_lenght: unknown field 'focal_lenght' (did you mean 'focal_length'? known: model, "
            "focal_length, size)");
  // No suggestion when nothing is close.
  EXPECT_EQ(ErrorOf([&] { doc.Root().CheckKeys({"lens"}); }), "k.yaml:1: camera: unknown field 'camera' (known: lens)");
}

TEST(YamlReaderTest, RepeatedKeyIsAnError) {
  const YamlDocument doc = YamlDocument::FromText("a: 1\nb: 2\na: 3\n", "d.yaml");
  EXPECT_EQ(ErrorOf([&] { doc.Root().CheckKeys({"a", "b"}); }), "d.yaml:3: a: field 'a' given twice (first at line 1)");
}

TEST(YamlReaderTest, RangesChoicesAndLengths) {
  const YamlDocument doc = YamlDocument::FromText("a: 1.5\nb: -2\nc: fishy\nd: [1, 2]\ne: 0\n", "r.yaml");
  const YamlNode r = doc.Root();
  EXPECT_EQ(ErrorOf([&] { r.Required("a").AsDoubleInRange(0, 1); }), "r.yaml:1: a: must be in [0, 1], got 1.5");
  EXPECT_EQ(ErrorOf([&] { r.Required("b").AsPositiveDouble(); }), "r.yaml:2: b: must be > 0, got -2");
  EXPECT_EQ(ErrorOf([&] {
              r.Required("c").AsChoice({"pinhole", "fisheye"});
            }),
            "r.yaml:3: c: unknown value 'fishy' (allowed: pinhole, fisheye)");
  EXPECT_EQ(ErrorOf([&] { r.Required("d").AsDoubles(3); }), "r.yaml:4: d: expected 3 numbers, got 2");
  EXPECT_EQ(ErrorOf([&] { r.Required("d").ElementsExactly(1); }), "r.yaml:4: d: expected 1 elements, got 2");
  EXPECT_EQ(ErrorOf([&] { r.Required("e").AsIntInRange(1, 9); }), "r.yaml:5: e: must be in [1, 9], got 0");
  EXPECT_EQ(r.Required("c").AsChoice({"x", "fishy"}), 1u);
}

TEST(YamlReaderTest, SyntaxErrorBecomesOneLineWithItsLine) {
  const std::string message = ErrorOf([] { YamlDocument::FromText("a: 1\nb: [1, 2\nc: 3\n", "s.yaml"); });
  ExpectError(message, "s.yaml:");
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
  const std::string tabs = ErrorOf([] { YamlDocument::FromText("a:\n\tb: 2\n", "tab.yaml"); });
  EXPECT_EQ(tabs, "tab.yaml:2: YAML syntax error at column 3: illegal map value");
}

TEST(YamlReaderTest, EmptyAndMultiDocumentFilesAreErrors) {
  EXPECT_EQ(ErrorOf([] { YamlDocument::FromText("# nothing\n", "e.yaml"); }),
            "e.yaml:1: the file holds no YAML content (expected a map of fields)");
  EXPECT_EQ(ErrorOf([] { YamlDocument::FromText("a: 1\n---\nb: 2\n", "m.yaml"); }),
            "m.yaml:3: the file holds 2 YAML documents; expected one");
}

TEST(YamlReaderTest, MissingFileNamesFileAndReason) {
  const std::string message = ErrorOf([] { YamlDocument::FromFile("/nonexistent/dir/studio.yaml"); });
  EXPECT_EQ(message, "/nonexistent/dir/studio.yaml: cannot open file: No such file or directory");
  const std::filesystem::path dir = testing::ScratchDir();
  ExpectError(ErrorOf([&] { YamlDocument::FromFile(dir); }), dir.string() + ": cannot read file: Is a directory");
}

TEST(YamlReaderTest, ReadsAFileFromDisk) {
  const std::filesystem::path path = testing::ScratchDir() / "f.yaml";
  std::ofstream(path) << "x: 1\n";
  EXPECT_EQ(YamlDocument::FromFile(path).Root().Required("x").AsInt(), 1);
  EXPECT_EQ(YamlDocument::FromFile(path).file(), path.string());
}

TEST(YamlReaderTest, LineOfFollowsDottedPathsAndFallsBackToAncestors) {
  const YamlDocument doc = YamlDocument::FromText(kText, "t.yaml");
  EXPECT_EQ(doc.LineOf("camera.size"), 6);
  EXPECT_EQ(doc.LineOf("list[1].b"), 10);
  EXPECT_EQ(doc.LineOf("list[1]"), 9);
  EXPECT_EQ(doc.LineOf("list[7].b"), 7);       // no such element: the sequence's line
  EXPECT_EQ(doc.LineOf("camera.nothing"), 4);  // no such field: its map's line
  EXPECT_EQ(doc.LineOf(""), 1);
  EXPECT_EQ(ErrorOf([&] { doc.FailAt("list[1].b", "bad b"); }), "t.yaml:10: list[1].b: bad b");
  // Looking lines up never changes the document (yaml-cpp's Node::operator= would).
  EXPECT_EQ(doc.Root().Required("name").AsString(), "studio");
  EXPECT_EQ(doc.Root().Required("list").Elements().size(), 2u);
}

TEST(YamlReaderTest, ClosestNameAcceptsOnlyPlausibleTypos) {
  const std::vector<std::string> known = {"image_width", "image_height", "params", "model"};
  EXPECT_EQ(ClosestName("image_widht", known), "image_width");  // one transposition
  EXPECT_EQ(ClosestName("parms", known), "params");
  EXPECT_EQ(ClosestName("translation", known), "");
}

// yaml-cpp 0.7 loops without end (allocating) on a ',' outside a flow list where a node begins (found by the fuzz
// targets, docs/fuzzing.md): refused with one line naming the file and the line. A ',' inside flow lists, quotes,
// comments and block scalars is still read.
TEST(YamlReaderTest, WhatYamlCppLoopsOnIsRefusedNotAHang) {
  const std::vector<std::pair<std::string, int>> stuck = {
      {",s", 1}, {"# c\n, a: 1\n", 2}, {"!nrk,idb", 1}, {"--- &x ,", 1},
      {std::string("\0,", 2), 1}, {"'', a", 1}, {"\"x\" ,", 1}, {"[1], 2", 1}, {"!(W\n[]!!strrW,W\n", 2}};
  for (const auto& [text, line] : stuck) {
    const std::string error = ErrorOf([&] { YamlDocument::FromText(text, "c.yaml"); });
    EXPECT_EQ(error.rfind("c.yaml:" + std::to_string(line) + ": YAML syntax error at column ", 0), 0u) << error;
    EXPECT_NE(error.find("the parser does not advance"), std::string::npos) << error;
  }
  const YamlDocument doc = YamlDocument::FromText(
      "a: [1\n  , 2]\nb: 'x\n  , y'\nc: |\n  , z\nd: x, y # , w\ne: {p: 1\n , q: 2}\nf: 'it''s'\n", "ok.yaml");
  EXPECT_EQ(doc.Root().Required("a").AsDoubles(2), (std::vector<double>{1, 2}));
  EXPECT_EQ(doc.Root().Required("b").AsString(), "x , y");
  EXPECT_EQ(doc.Root().Required("c").AsString(), ", z\n");
  EXPECT_EQ(doc.Root().Required("d").AsString(), "x, y");
  EXPECT_EQ(doc.Root().Required("f").AsString(), "it's");
}

}  // namespace
}  // namespace lightcap
