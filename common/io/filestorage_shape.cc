// Shape checks on a cv::FileStorage text before OpenCV parses it (docs/fuzzing.md, "calibration").
#include "common/io/filestorage_shape.h"

#include <cctype>
#include <string_view>

#include "common/base/error.h"

namespace lightcap {
namespace {

int LineOf(const std::string& text, std::size_t pos) {
  int line = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

// Nothing but spaces or a comment from `from` to the end of the line.
bool BlankFrom(std::string_view line, std::size_t from) {
  const std::size_t r = line.find_first_not_of(' ', from);
  return r == std::string_view::npos || line[r] == '#';
}

}  // namespace

void CheckFileStorageXmlShape(const std::string& text, const std::string& file) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text.compare(first, 5, "<?xml") != 0) return;
  const auto fail = [&](const std::string& why) { throw InputError({file, 0, ""}, "malformed FileStorage XML: " + why); };
  const std::size_t prolog_end = text.find("?>", first);
  if (prolog_end == std::string::npos) fail("the <?xml ...?> prolog does not end");
  const std::size_t root = text.find("<opencv_storage>", prolog_end);
  if (root == std::string::npos) fail("no <opencv_storage> element after the prolog");
  const std::size_t last = text.find_last_not_of(" \t\r\n");
  if (last == std::string::npos || last + 1 < 17 || text.compare(last + 1 - 17, 17, "</opencv_storage>") != 0)
    fail("the file does not end with </opencv_storage>");
  bool open = false;
  for (std::size_t i = prolog_end + 2; i < text.size(); ++i) {
    if (text[i] == '<') {
      if (open) fail("a '<' inside a tag at byte " + std::to_string(i));
      open = true;
    } else if (text[i] == '>') {
      open = false;
    } else if (text[i] == '\0') {
      fail("a NUL byte at " + std::to_string(i));
    }
  }
}

void CheckFileStorageYamlShape(const std::string& text, const std::string& file) {
  const std::size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  if (text.compare(start, 5, "%YAML") != 0) return;
  const auto fail = [&file](int line, const std::string& why) {
    throw InputError({file, line, ""}, "malformed FileStorage YAML: " + why);
  };
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) fail(LineOf(text, nul), "a NUL byte");
  // The top-level map's column, found as OpenCV's YAMLParser::parse finds its start (directives and comments
  // skipped, a first `---` stepped over); -1 until then.
  int root_col = -1;
  bool after_marker = false;  // a `---` was stepped over
  bool ended = false;
  int line_no = 0;
  for (std::size_t begin = start; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t k = line.find_first_not_of(' ');
    if (k == std::string_view::npos || line[k] == '#') continue;  // blank or a comment: OpenCV skips it
    if (line[k] == '\t') fail(line_no, "a tab in the indentation (YAML has none)");
    const int col = static_cast<int>(k);
    if (ended) fail(line_no, "text after the end of the top-level map (a calibration file is one map)");
    if (root_col < 0) {
      // Before a `---`: directive lines are skipped, and OpenCV starts the document only at a letter, digit, '_' or
      // '-' (and refuses the rest). After one, the document starts at any byte OpenCV counts printable (>= 0x20,
      // bytes >= 0x80 too), on that line or a later one.
      if (!after_marker && line[k] == '%') continue;
      if (!after_marker && line.compare(k, 3, "---") == 0) {
        after_marker = true;
        if (BlankFrom(line, k + 3)) continue;  // the map begins on a later line
        k = line.find_first_not_of(' ', k + 3);
      }
      if (line.compare(k, 3, "...") == 0) fail(line_no, "the document ends (`...`) before its first key");
      const char c = line[k];
      if (c == '-') fail(line_no, "the top level is a sequence; a calibration file is a map of `key: value` lines");
      if (c == '[' || c == '{') fail(line_no, "the top level is a flow collection; a calibration file is a map of "
                                              "`key: value` lines");
      if (!after_marker && !std::isalnum(static_cast<unsigned char>(c)) && c != '_') return;  // OpenCV refuses it
      root_col = static_cast<int>(k);
      continue;
    }
    const bool marker = line.compare(k, 3, "...") == 0 || line.compare(k, 3, "---") == 0;
    if (col < root_col || (col == root_col && line.compare(k, 3, "...") == 0)) {
      if (!marker || !BlankFrom(line, k + 3)) {
        fail(line_no, "a line starting left of the top-level map's first key (column " + std::to_string(root_col + 1) +
                          ") ends the map: only `...` or `---` may stand there, and nothing after it");
      }
      ended = true;
    }
  }
}

}  // namespace lightcap
