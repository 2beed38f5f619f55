#include "output_guard.h"

#include <sys/stat.h>

#include <filesystem>

#include "cli_args.h"

namespace visualloc::cli {
namespace {

namespace fs = std::filesystem;

// True when both paths name the same existing file.
bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

// An absolute, lexically normal path (the file need not exist): to tell that
// two outputs not yet written are one.
std::string normalized(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::path(path).lexically_normal().string() : p.string();
}

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

OutputGuard::OutputGuard(std::vector<std::string> inputs, bool force) : inputs_(std::move(inputs)), force_(force) {}

void OutputGuard::check(const std::string& option, const std::string& path) {
  if (path.empty()) throw CliError(option + " needs a file name");
  for (const std::string& in : inputs_)
    if (sameFile(path, in) || normalized(path) == normalized(in))
      throw CliError(option + " " + path + " is an input of this command: never overwritten (not even with --force)");
  const std::string norm = normalized(path);
  for (const auto& [other, other_path] : outputs_)
    if (other_path == norm) throw CliError(option + " " + path + " is also the file of " + other);
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw CliError(option + " " + path + " is a folder, not a file");
  if (!fs::is_directory(folderOf(path), ec))
    throw CliError(option + " " + path + ": folder " + folderOf(path) + " does not exist");
  if (!force_ && fs::exists(path, ec)) throw CliError(option + " " + path + " exists (use --force to replace it)");
  outputs_.emplace_back(option, norm);
}

}  // namespace visualloc::cli
