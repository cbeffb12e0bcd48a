// Shape checks run on a cv::FileStorage text before OpenCV 4.6 parses it: inputs on which OpenCV's own parsers
// crash or never return (found by fuzzing, docs/fuzzing.md) are refused here with one line naming the file.
#pragma once

#include <string>

namespace lightcap {

// XML: a complete <?xml ...?> prolog, an <opencv_storage> root that closes at the end, no '<' inside a tag and no
// NUL byte (OpenCV's XML parser dereferences null on a prolog cut short). Other texts pass unchanged.
void CheckFileStorageXmlShape(const std::string& text, const std::string& file);

// YAML (a text beginning "%YAML", after an optional UTF-8 BOM): one top-level block map and nothing after it but
// an optional `...` or `---` line and blank or comment lines; no NUL byte. OpenCV's YAMLParser::parse never
// returns when text after the top-level collection has a lone '-' three bytes on. The end is found as OpenCV
// finds it: the map's column is that of its first key; the first later line that starts left of it (or a `...`
// in that column) ends it. Lines inside a flow collection cannot start left of it (OpenCV refuses those itself).
void CheckFileStorageYamlShape(const std::string& text, const std::string& file);

}  // namespace lightcap
