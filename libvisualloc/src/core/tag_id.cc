#include "visualloc/core/tag_id.h"

#include <cerrno>
#include <cstdlib>
#include <limits>

#include "visualloc/core/error.h"

namespace visualloc {

std::string TagId::toString() const { return family + ":" + std::to_string(id); }

TagId TagId::parse(const std::string& text, const std::string& source_file, int source_line,
                   const std::string& source_key) {
  const auto fail = [&](const std::string& what) {
    throw InputError(source_file, source_line, source_key,
                     "tag '" + text + "': " + what + " (expected family:id, e.g. tag36h11:7)");
  };
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) fail("no ':' between family and id");
  TagId out;
  out.family = text.substr(0, colon);
  const std::string id = text.substr(colon + 1);
  if (out.family.empty()) fail("empty family");
  for (const char c : out.family) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f) fail("the family has whitespace or a control character");
  }
  if (id.empty()) fail("empty id");
  const bool negative = id[0] == '-';
  if (negative && id.size() == 1) fail("the id '-' is not a whole decimal number");
  for (std::size_t i = negative ? 1 : 0; i < id.size(); ++i)
    if (id[i] < '0' || id[i] > '9') fail("the id '" + id + "' is not a whole decimal number");
  if (negative) fail("the id " + id + " is negative (ids are >= 0)");
  if (id.size() > 10) fail("the id " + id + " is out of range");
  errno = 0;
  const long long v = std::strtoll(id.c_str(), nullptr, 10);
  if (errno != 0 || v > std::numeric_limits<int>::max()) fail("the id " + id + " is out of range");
  out.id = static_cast<int>(v);
  return out;
}

}  // namespace visualloc
