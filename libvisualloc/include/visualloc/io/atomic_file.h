// Writing files so that a crash or a full disk never leaves a half-written
// output and never touches the input: write `path`.tmp.<pid>.<n> in the same
// folder, fsync, rename onto `path` (POSIX rename is atomic), fsync the folder.
#pragma once

#include <string>

namespace visualloc {

// Writes `content` to `path` atomically: readers see the old file or the
// whole new one. Throws InputError naming the path when the folder does not
// exist, `path` is a folder, or the write fails (the tmp file is removed).
void writeFileAtomically(const std::string& path, const std::string& content);

// Reads a whole file; throws InputError naming the path if it is missing,
// not a regular file, or cannot be read.
std::string readWholeFile(const std::string& path);

// True if `path` is an existing regular file (or a link to one).
bool fileExists(const std::string& path);
// True if `path` is an existing folder (or a link to one).
bool directoryExists(const std::string& path);

}  // namespace visualloc
