// Whole-file text reading and crash-safe replacement, with InputErrors that carry the system's reason.
#pragma once

#include <filesystem>
#include <string>

namespace lightcap {

// Reads a whole file as bytes. Throws InputError naming the file (as `path` was given) and the system's reason
// when it cannot be opened or read: "studio.yaml: cannot open file: No such file or directory".
std::string ReadTextFile(const std::filesystem::path& path);

// Replaces `path` with `text`: writes "<path>.tmp" in the same folder, flushes it, then renames it over `path`,
// so a reader sees the old file or the new one, never half of one. Throws InputError with the system's reason
// when it cannot; the temporary file is removed then.
void WriteTextFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace lightcap
