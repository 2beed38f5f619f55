// Writing files so that a crash or a full disk never leaves a half-written
// output and never touches the input: write `path`.tmp.<pid>, flush, rename.
#pragma once

#include <string>

namespace visualloc {

// Writes `content` to `path` atomically. Throws InputError naming the path
// when the folder does not exist or the write fails.
void writeFileAtomically(const std::string& path, const std::string& content);

// Reads a whole file; throws InputError naming the path if it cannot.
std::string readWholeFile(const std::string& path);

bool fileExists(const std::string& path);

}  // namespace visualloc
