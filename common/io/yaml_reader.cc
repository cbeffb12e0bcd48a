// Strict YAML reading with file:line: field errors.
#include "common/io/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <system_error>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include "common/base/error.h"
#include "common/io/text_file.h"

namespace lightcap {

struct YamlNode::Source {
  std::string file;
};

namespace {

// yaml-cpp marks are 0-based with -1 for "no mark"; lightcap lines are 1-based with 0 for unknown.
int LineOfMark(const YAML::Mark& mark, int fallback) { return mark.line >= 0 ? mark.line + 1 : fallback; }

int NodeLine(const YAML::Node& node, int fallback) {
  return node.IsDefined() ? LineOfMark(node.Mark(), fallback) : fallback;
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

// Shortest text that reads back as the same double.
std::string FormatNumber(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

bool IsYamlNonFinite(std::string_view s) {
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == ".inf" || lower == "+.inf" || lower == "-.inf" || lower == ".nan";
}

// Strips one leading '+' (YAML allows it, std::from_chars does not); rejects "+-1".
bool StripPlus(std::string_view* s) {
  if (!s->empty() && (*s)[0] == '+') {
    s->remove_prefix(1);
    if (s->empty() || (*s)[0] == '-' || (*s)[0] == '+') return false;
  }
  return true;
}

// Optimal-string-alignment distance: Levenshtein plus adjacent transpositions ("lenght" → "length" is 1).
std::size_t EditDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

// Counts yaml-cpp's parse events and throws past `limit`: yaml-cpp 0.7 loops without end on some malformed
// documents (a ',' outside a flow list where a node begins: ",s", "[1], 2"; docs/fuzzing.md), emitting a node
// per turn without reading a byte. A document of n bytes has fewer than 4n + 64 events, so the limit only stops
// that loop.
class EventLimit : public YAML::EventHandler {
 public:
  explicit EventLimit(std::size_t text_size) : limit_(4 * text_size + 64) {}
  void OnDocumentStart(const YAML::Mark& m) override { Tick(m); }
  void OnDocumentEnd() override { Tick(last_); }
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { Tick(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { Tick(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { Tick(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    Tick(m);
  }
  void OnSequenceEnd() override { Tick(last_); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    Tick(m);
  }
  void OnMapEnd() override { Tick(last_); }

  struct Stuck {
    YAML::Mark mark;
  };

 private:
  void Tick(const YAML::Mark& m) {
    last_ = m;
    if (++count_ > limit_) throw Stuck{m};
  }
  std::size_t limit_, count_ = 0;
  YAML::Mark last_;
};

// Throws an InputError when yaml-cpp would loop on `text` (EventLimit); its own errors are left to LoadAll.
void RefuseWhatYamlCppLoopsOn(const std::string& text, const std::string& file_name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  EventLimit limit(text.size());
  try {
    while (parser.HandleNextDocument(limit)) {
    }
  } catch (const EventLimit::Stuck& stuck) {
    throw InputError({file_name, LineOfMark(stuck.mark, 0), ""},
                     "YAML syntax error at column " + std::to_string(stuck.mark.column + 1) +
                         ": the parser does not advance (a ',' outside a [ ] or { } list?)");
  } catch (const YAML::Exception&) {
  }
}

}  // namespace

std::string ClosestName(std::string_view name, const std::vector<std::string>& known) {
  const std::size_t limit = std::max<std::size_t>(1, name.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const std::string& k : known) {
    const std::size_t d = EditDistance(name, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------------------
// YamlNode

const std::string& YamlNode::file() const { return source_->file; }

void YamlNode::Fail(const std::string& problem) const { throw InputError({source_->file, line_, path_}, problem); }

std::string YamlNode::Describe() const {
  if (IsNull()) return "nothing (null)";
  if (node_.IsMap()) return "a map";
  if (node_.IsSequence()) return "a sequence";
  return "'" + node_.Scalar() + "'";
}

std::string YamlNode::ChildPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void YamlNode::RequireMap() const {
  if (!node_.IsMap()) Fail("expected a map of fields, got " + Describe());
}

YAML::Node YamlNode::FindRaw(std::string_view key, int* key_line) const {
  RequireMap();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      *key_line = LineOfMark(it->first.Mark(), line_);
      return it->second;
    }
  }
  *key_line = 0;
  return YAML::Node(YAML::NodeType::Undefined);
}

YamlNode YamlNode::Child(const YAML::Node& value, std::string_view key, int key_line) const {
  return YamlNode(value, source_, ChildPath(key), key_line > 0 ? key_line : line_);
}

void YamlNode::CheckKeys(std::initializer_list<std::string_view> known) const {
  CheckKeys(std::vector<std::string>(known.begin(), known.end()));
}

void YamlNode::CheckKeys(const std::vector<std::string>& known) const {
  RequireMap();
  std::vector<std::pair<std::string, int>> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const int key_line = LineOfMark(it->first.Mark(), line_);
    if (!it->first.IsScalar()) {
      throw InputError({source_->file, key_line, path_},
                       "field names must be plain text, got a " + std::string(it->first.IsMap() ? "map" : "sequence"));
    }
    const std::string& key = it->first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      const std::string hint = ClosestName(key, known);
      std::string problem = "unknown field '" + key + "' (";
      if (!hint.empty()) problem += "did you mean '" + hint + "'? ";
      problem += "known: " + Join(known) + ")";
      throw InputError({source_->file, key_line, ChildPath(key)}, problem);
    }
    for (const auto& [name, first_line] : seen) {
      if (name == key) {
        throw InputError({source_->file, key_line, ChildPath(key)},
                         "field '" + key + "' given twice (first at line " + std::to_string(first_line) + ")");
      }
    }
    seen.emplace_back(key, key_line);
  }
}

bool YamlNode::Has(std::string_view key) const {
  int key_line = 0;
  const YAML::Node value = FindRaw(key, &key_line);
  return value.IsDefined() && !value.IsNull();
}

YamlNode YamlNode::Required(std::string_view key) const {
  int key_line = 0;
  const YAML::Node value = FindRaw(key, &key_line);
  if (!value.IsDefined()) {
    throw InputError({source_->file, line_, ChildPath(key)}, "missing required field '" + std::string(key) + "'");
  }
  if (value.IsNull()) {
    throw InputError({source_->file, key_line, ChildPath(key)},
                     "required field '" + std::string(key) + "' has no value");
  }
  return Child(value, key, key_line);
}

std::optional<YamlNode> YamlNode::Optional(std::string_view key) const {
  int key_line = 0;
  const YAML::Node value = FindRaw(key, &key_line);
  if (!value.IsDefined() || value.IsNull()) return std::nullopt;
  return Child(value, key, key_line);
}

std::string YamlNode::OptionalString(std::string_view key, const std::string& fallback) const {
  const std::optional<YamlNode> n = Optional(key);
  return n ? n->AsString() : fallback;
}

double YamlNode::OptionalDouble(std::string_view key, double fallback) const {
  const std::optional<YamlNode> n = Optional(key);
  return n ? n->AsDouble() : fallback;
}

std::vector<YamlNode> YamlNode::Elements(std::size_t min_size) const {
  if (!node_.IsSequence()) Fail("expected a sequence, got " + Describe());
  if (node_.size() < min_size) {
    Fail("expected at least " + std::to_string(min_size) + " element" + (min_size == 1 ? "" : "s") + ", got " +
         std::to_string(node_.size()));
  }
  std::vector<YamlNode> out;
  out.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    const YAML::Node element = node_[i];
    out.push_back(YamlNode(element, source_, path_ + "[" + std::to_string(i) + "]", NodeLine(element, line_)));
  }
  return out;
}

std::vector<YamlNode> YamlNode::ElementsExactly(std::size_t size) const {
  if (!node_.IsSequence()) Fail("expected a sequence of " + std::to_string(size) + " elements, got " + Describe());
  if (node_.size() != size) {
    Fail("expected " + std::to_string(size) + " elements, got " + std::to_string(node_.size()));
  }
  return Elements(size);
}

std::string YamlNode::AsString() const {
  if (!node_.IsScalar()) Fail("expected a text value, got " + Describe());
  return node_.Scalar();
}

std::string YamlNode::AsNonEmptyString() const {
  std::string s = AsString();
  if (s.empty()) Fail("must not be empty");
  return s;
}

double YamlNode::AsDouble() const {
  if (!node_.IsScalar()) Fail("expected a number, got " + Describe());
  const std::string& text = node_.Scalar();
  if (IsYamlNonFinite(text)) Fail("expected a finite number, got '" + text + "'");
  std::string_view s = text;
  double value = 0.0;
  if (StripPlus(&s) && !s.empty()) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec == std::errc::result_out_of_range && end == s.data() + s.size()) {
      Fail("number out of range: '" + text + "'");
    }
    if (ec == std::errc() && end == s.data() + s.size()) {
      if (!std::isfinite(value)) Fail("expected a finite number, got '" + text + "'");
      return value;
    }
  }
  Fail("expected a number, got '" + text + "'");
}

double YamlNode::AsDoubleInRange(double lo, double hi) const {
  const double v = AsDouble();
  if (v < lo || v > hi) Fail("must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "], got " + node_.Scalar());
  return v;
}

double YamlNode::AsPositiveDouble() const {
  const double v = AsDouble();
  if (!(v > 0.0)) Fail("must be > 0, got " + node_.Scalar());
  return v;
}

int YamlNode::AsInt() const {
  if (!node_.IsScalar()) Fail("expected an integer, got " + Describe());
  const std::string& text = node_.Scalar();
  std::string_view s = text;
  if (StripPlus(&s) && !s.empty()) {
    int value = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec == std::errc() && end == s.data() + s.size()) return value;
    if (ec == std::errc::result_out_of_range && end == s.data() + s.size()) {
      Fail("integer out of range: '" + text + "'");
    }
  }
  Fail("expected an integer, got '" + text + "'");
}

int YamlNode::AsIntInRange(int lo, int hi) const {
  const int v = AsInt();
  if (v < lo || v > hi) {
    Fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
  return v;
}

bool YamlNode::AsBool() const {
  if (!node_.IsScalar()) Fail("expected true or false, got " + Describe());
  const std::string& s = node_.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  Fail("expected true or false, got '" + s + "'");
}

std::vector<double> YamlNode::AsDoubles(std::size_t size) const {
  if (!node_.IsSequence()) Fail("expected a sequence of " + std::to_string(size) + " numbers, got " + Describe());
  if (node_.size() != size) {
    Fail("expected " + std::to_string(size) + " numbers, got " + std::to_string(node_.size()));
  }
  std::vector<double> out;
  out.reserve(size);
  for (const YamlNode& e : Elements(size)) out.push_back(e.AsDouble());
  return out;
}

std::size_t YamlNode::AsChoice(std::initializer_list<std::string_view> allowed) const {
  const std::string s = AsString();
  std::size_t i = 0;
  std::vector<std::string> names;
  for (std::string_view a : allowed) {
    if (s == a) return i;
    names.emplace_back(a);
    ++i;
  }
  Fail("unknown value '" + s + "' (allowed: " + Join(names) + ")");
}

// ---------------------------------------------------------------------------------------------------------
// YamlDocument

YamlDocument YamlDocument::FromText(const std::string& text, const std::string& file_name) {
  auto source = std::make_shared<YamlNode::Source>();
  source->file = file_name;
  std::vector<YAML::Node> documents;
  RefuseWhatYamlCppLoopsOn(text, file_name);
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw InputError({file_name, LineOfMark(e.mark, 0), ""},
                     "YAML syntax error at column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError({file_name, LineOfMark(e.mark, 0), ""}, "cannot read YAML: " + e.msg);
  }
  if (documents.empty() || documents[0].IsNull()) {
    throw InputError({file_name, 1, ""}, "the file holds no YAML content (expected a map of fields)");
  }
  if (documents.size() > 1) {
    throw InputError({file_name, NodeLine(documents[1], 0), ""},
                     "the file holds " + std::to_string(documents.size()) + " YAML documents; expected one");
  }
  return YamlDocument(documents[0], std::move(source));
}

YamlDocument YamlDocument::FromFile(const std::filesystem::path& path) {
  return FromText(ReadTextFile(path), path.string());
}

YamlNode YamlDocument::Root() const { return YamlNode(root_, source_, "", NodeLine(root_, 1)); }

const std::string& YamlDocument::file() const { return source_->file; }

int YamlDocument::LineOf(std::string_view dotted_path) const {
  YAML::Node cur = root_;
  int line = NodeLine(root_, 1);
  std::size_t pos = 0;
  while (pos < dotted_path.size()) {
    if (dotted_path[pos] == '.') {
      ++pos;
      continue;
    }
    if (dotted_path[pos] == '[') {
      const std::size_t close = dotted_path.find(']', pos);
      if (close == std::string_view::npos) return line;
      std::size_t index = 0;
      const auto [end, ec] = std::from_chars(dotted_path.data() + pos + 1, dotted_path.data() + close, index);
      if (ec != std::errc() || end != dotted_path.data() + close) return line;
      if (!cur.IsSequence() || index >= cur.size()) return line;
      const YAML::Node& parent = cur;  // const operator[] never inserts
      const YAML::Node next = parent[index];
      line = NodeLine(next, line);
      cur.reset(next);  // rebinds; operator= would overwrite the document's node (yaml-cpp semantics)
      pos = close + 1;
      continue;
    }
    const std::size_t end = std::min(dotted_path.find('.', pos), dotted_path.find('[', pos));
    const std::string_view key = dotted_path.substr(pos, end == std::string_view::npos ? end : end - pos);
    if (!cur.IsMap()) return line;
    bool found = false;
    for (auto it = cur.begin(); it != cur.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key) {
        line = LineOfMark(it->first.Mark(), line);
        const YAML::Node next = it->second;
        cur.reset(next);
        found = true;
        break;
      }
    }
    if (!found) return line;
    pos = end == std::string_view::npos ? dotted_path.size() : end;
  }
  return line;
}

void YamlDocument::FailAt(const std::string& dotted_path, const std::string& problem) const {
  throw InputError({source_->file, LineOf(dotted_path), dotted_path}, problem);
}

}  // namespace lightcap
