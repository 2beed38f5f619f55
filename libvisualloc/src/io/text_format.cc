#include "io/text_format.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#if !defined(__cpp_lib_to_chars)
#include <locale.h>  // newlocale / uselocale / strtod_l (POSIX, glibc)
#endif

namespace visualloc {
namespace io_internal {
namespace {

#if !defined(__cpp_lib_to_chars)
// Older standard libraries (GCC < 11, Ubuntu 20.04) have no floating-point
// <charconv>: use the C library in an explicit "C" locale instead.
locale_t cLocale() {
  static const locale_t loc = newlocale(LC_ALL_MASK, "C", static_cast<locale_t>(0));
  return loc;
}
#endif

}  // namespace

void appendDouble(std::string* out, double value) {
  if (std::isnan(value)) {
    *out += "nan";
    return;
  }
  if (std::isinf(value)) {
    *out += value > 0 ? "inf" : "-inf";
    return;
  }
  char buf[64];
#if defined(__cpp_lib_to_chars)
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);  // shortest round trip
  out->append(buf, res.ptr);
#else
  const locale_t old = uselocale(cLocale());
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, value);
    if (digits == 17 || strtod_l(buf, nullptr, cLocale()) == value) break;
  }
  uselocale(old);
  *out += buf;
#endif
}

std::string formatDouble(double value) {
  std::string s;
  appendDouble(&s, value);
  return s;
}

void appendInt64(std::string* out, std::int64_t value) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  out->append(buf, res.ptr);
}

bool parseDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') ++begin;  // from_chars rejects a leading '+'; a file may have one
  if (begin == end) return false;
#if defined(__cpp_lib_to_chars)
  const auto res = std::from_chars(begin, end, *value);
  // Out of range (1e999) is an error; so is anything left unparsed.
  return res.ec == std::errc() && res.ptr == end;
#else
  // strtod_l needs a terminated string and would skip leading spaces.
  if (std::isspace(static_cast<unsigned char>(*begin))) return false;
  char buf[128];
  std::string heap;
  const std::size_t n = static_cast<std::size_t>(end - begin);
  const char* s = buf;
  if (n < sizeof(buf)) {
    std::copy(begin, end, buf);
    buf[n] = '\0';
  } else {
    heap.assign(begin, end);
    s = heap.c_str();
  }
  char* stop = nullptr;
  errno = 0;
  *value = strtod_l(s, &stop, cLocale());
  if (stop != s + n) return false;
  if (errno == ERANGE && std::isinf(*value)) return false;
  return true;
#endif
}

bool parseInt64(std::string_view text, std::int64_t* value) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') ++begin;
  if (begin == end) return false;
  const auto res = std::from_chars(begin, end, *value, 10);
  return res.ec == std::errc() && res.ptr == end;
}

bool parseInt(std::string_view text, int* value) {
  std::int64_t v = 0;
  if (!parseInt64(text, &v)) return false;
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) return false;
  *value = static_cast<int>(v);
  return true;
}

bool isValidName(std::string_view name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f) return false;  // whitespace and control characters
    switch (c) {
      case ',': case '"': case '\'': case '/': case '\\': case '#':
        return false;
      default:
        break;
    }
  }
  return true;
}

const char* validNameRule() {
  return "must be a non-empty name without spaces, control characters or any of , \" ' / \\ #";
}

}  // namespace io_internal
}  // namespace visualloc
