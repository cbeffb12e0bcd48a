// Strict reading of YAML input files (yaml-cpp) with one-line InputErrors "file:line: field.path: problem".
//
// This header exposes yaml-cpp types: include it from .cc files only and link yaml-cpp where it is used
// (lightcap::common links it PRIVATE). Every read either returns a value of the asked type or throws an
// InputError whose location names the file, the 1-based line and the dotted field path
// ("cameras[2].intrinsics.model"). Line rules:
//   - a node that is the value of a map key reports the line of its key (where the user typed the field name);
//   - a sequence element reports the line where it starts; the root reports its first line;
//   - a missing required field reports the line of the map that should hold it.
//
// Example:
//   YamlDocument doc = YamlDocument::FromFile("studio.yaml");
//   YamlNode root = doc.Root();
//   root.CheckKeys({"format", "name", "cameras"});        // unknown or repeated keys → InputError
//   std::string name = root.OptionalString("name", "");
//   for (const YamlNode& cam : root.Required("cameras").Elements(1)) {
//     double fx = cam.Required("fx").AsDouble();           // "expected a number, got 'abc'"
//   }
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/io/text_file.h"

namespace lightcap {

// Of `known`, the name closest to `name` by edit distance when it is close enough to be a plausible typo
// (at most max(1, |name|/3) edits); empty otherwise. For "did you mean" hints.
std::string ClosestName(std::string_view name, const std::vector<std::string>& known);

// One node of a parsed document with its location. Cheap to copy; keeps its document alive.
class YamlNode {
 public:
  // The dotted path of this node ("" for the root), its file name, its 1-based line (see the rules above).
  const std::string& path() const { return path_; }
  const std::string& file() const;
  int line() const { return line_; }
  const YAML::Node& raw() const { return node_; }

  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }
  bool IsNull() const { return !node_.IsDefined() || node_.IsNull(); }

  // --- maps ---
  // Fails unless this is a map whose keys are plain strings, each one of `known` and given once. The first
  // offending key is reported at its own line: "unknown field 'focal_lenght' (did you mean 'focal_length'?
  // known: ...)" or "field 'id' given twice (first at line 3)".
  void CheckKeys(std::initializer_list<std::string_view> known) const;
  void CheckKeys(const std::vector<std::string>& known) const;
  // True when `key` is present with a non-null value. Fails if this is not a map.
  bool Has(std::string_view key) const;
  // The value of `key`. Fails with "missing required field" (at this map's line) when absent or null.
  YamlNode Required(std::string_view key) const;
  // The value of `key`, or nullopt when absent or null.
  std::optional<YamlNode> Optional(std::string_view key) const;
  // Shorthands for optional scalars with a default.
  std::string OptionalString(std::string_view key, const std::string& fallback) const;
  double OptionalDouble(std::string_view key, double fallback) const;

  // --- sequences ---
  // The elements of this sequence; fails unless it is a sequence with at least `min_size` elements.
  std::vector<YamlNode> Elements(std::size_t min_size = 0) const;
  // The elements; fails unless it is a sequence of exactly `size` elements ("expected 3 elements, got 2").
  std::vector<YamlNode> ElementsExactly(std::size_t size) const;

  // --- scalars ---
  // Any scalar as text (a number keeps its spelling). Fails for a map, a sequence or null.
  std::string AsString() const;
  // A scalar that is not empty.
  std::string AsNonEmptyString() const;
  // A finite decimal number ("expected a number, got 'abc'"; ".nan"/".inf" are rejected).
  double AsDouble() const;
  // A finite number within [lo, hi] ("must be in [0, 1], got 1.5").
  double AsDoubleInRange(double lo, double hi) const;
  // A finite number > 0 ("must be > 0, got -2").
  double AsPositiveDouble() const;
  // An integer written without fraction or exponent that fits an int ("expected an integer, got '2.5'").
  int AsInt() const;
  // An integer within [lo, hi].
  int AsIntInRange(int lo, int hi) const;
  // true/True/TRUE/false/False/FALSE.
  bool AsBool() const;
  // A sequence of exactly `size` finite numbers ("expected 3 numbers, got 2").
  std::vector<double> AsDoubles(std::size_t size) const;
  // The index in `allowed` of this scalar's text; fails with "unknown value 'x' (allowed: a, b, c)".
  std::size_t AsChoice(std::initializer_list<std::string_view> allowed) const;

  // Throws InputError{file, line(), path()} with `problem`.
  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  friend class YamlDocument;
  struct Source;
  YamlNode(YAML::Node node, std::shared_ptr<const Source> source, std::string path, int line)
      : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)), line_(line) {}

  // The raw value of key, or an invalid node; also the line of the key (0 when absent).
  YAML::Node FindRaw(std::string_view key, int* key_line) const;
  YamlNode Child(const YAML::Node& value, std::string_view key, int key_line) const;
  std::string ChildPath(std::string_view key) const;
  std::string Describe() const;  // "'abc'", "a map", "a sequence", "nothing (null)"
  void RequireMap() const;

  YAML::Node node_;
  std::shared_ptr<const Source> source_;
  std::string path_;
  int line_ = 0;
};

// A parsed YAML document and its file name.
class YamlDocument {
 public:
  // Parses `text`; a YAML syntax error becomes InputError "file:line: YAML syntax error at column c: ...".
  // An empty document (only comments/whitespace) is an error too.
  static YamlDocument FromText(const std::string& text, const std::string& file_name);
  // ReadTextFile + FromText, the file named as `path` was given.
  static YamlDocument FromFile(const std::filesystem::path& path);

  YamlNode Root() const;
  const std::string& file() const;

  // The 1-based line of the node at `dotted_path` ("cameras[2].intrinsics.model"), by the rules above; when
  // part of the path does not exist, the line of its deepest existing ancestor (1 for nothing).
  int LineOf(std::string_view dotted_path) const;
  // Throws InputError{file, LineOf(dotted_path), dotted_path} with `problem`: for problems found after
  // reading (cross-field checks) that still need a line.
  [[noreturn]] void FailAt(const std::string& dotted_path, const std::string& problem) const;

 private:
  YamlDocument(YAML::Node root, std::shared_ptr<const YamlNode::Source> source)
      : root_(std::move(root)), source_(std::move(source)) {}

  YAML::Node root_;
  std::shared_ptr<const YamlNode::Source> source_;
};

}  // namespace lightcap
