// The outputs of a sub-command, checked before it does any work, so that a
// user's files are never lost and a long run never fails at its last step:
//   - an output is never one of the inputs, even with --force (compared by
//     device and inode: another spelling of the same file is caught too);
//   - no two outputs are the same file;
//   - an existing output is refused unless --force;
//   - the output's folder exists and the output is not a folder.
// Violations throw CliError naming the option and the path (exit status 2).
// The files themselves are then written with writeFileAtomically (a temp file
// renamed into place), so a crash leaves the old file or the whole new one.
#pragma once

#include <string>
#include <vector>

namespace visualloc::cli {

class OutputGuard {
 public:
  // inputs: every file the command reads (missing ones are ignored).
  OutputGuard(std::vector<std::string> inputs, bool force);

  // Checks one output, given as `option` (e.g. "--out") and its path.
  void check(const std::string& option, const std::string& path);

 private:
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, std::string>> outputs_;  // option, normalized path
  bool force_;
};

}  // namespace visualloc::cli
