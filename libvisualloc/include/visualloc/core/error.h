// Errors of the core library.
//
// One choice, used throughout the core: bad input (a file, a value, an image)
// is reported by throwing visualloc::InputError at the API edge; the message
// names the file, the line and the key where they are known, e.g.
//   "map.yaml:12: key 'tags[3].size': must be > 0, got -0.2".
// Internal invariants that can only fail through a bug use assert.
#pragma once

#include <stdexcept>
#include <string>

namespace visualloc {

class InputError : public std::runtime_error {
 public:
  // file: path as the user gave it ("" if none); line: 1-based, 0 if unknown;
  // key: dotted key path or CSV column ("" if none).
  InputError(const std::string& file, int line, const std::string& key,
             const std::string& what);
  explicit InputError(const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string key_;
};

}  // namespace visualloc
