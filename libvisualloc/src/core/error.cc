#include "visualloc/core/error.h"

namespace visualloc {
namespace {

std::string formatMessage(const std::string& file, int line, const std::string& key,
                          const std::string& what) {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  if (!key.empty()) out += "key '" + key + "': ";
  return out + what;
}

}  // namespace

InputError::InputError(const std::string& file, int line, const std::string& key,
                       const std::string& what)
    : std::runtime_error(formatMessage(file, line, key, what)), file_(file), line_(line), key_(key) {}

InputError::InputError(const std::string& what) : std::runtime_error(what) {}

}  // namespace visualloc
