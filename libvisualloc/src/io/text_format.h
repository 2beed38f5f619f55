// Locale-independent number text for the io module (internal).
//
// Numbers in this project's files are C-locale text: '.' as the decimal
// point, whatever LC_NUMERIC the process runs with (Qt and ROS tools may set
// it). Doubles are written with the fewest digits that read back to the
// same bits (full precision), integers exactly (no double round trip).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace visualloc {
namespace io_internal {

// Shortest decimal text that parses back to exactly `value`. Finite values
// only (callers validate first); "nan"/"inf" are returned for the others.
std::string formatDouble(double value);
void appendDouble(std::string* out, double value);
void appendInt64(std::string* out, std::int64_t value);

// Parse the whole of `text` (no leading/trailing characters of any kind).
// Return false on an empty text, junk, or a value out of range. parseDouble
// accepts "nan"/"inf" as numbers: callers check finiteness themselves so
// that they can say "not finite" rather than "not a number".
bool parseDouble(std::string_view text, double* value);
bool parseInt64(std::string_view text, std::int64_t* value);
bool parseInt(std::string_view text, int* value);

// A name used as a CSV field, a folder name (images/<camera>/) or a plain
// YAML scalar: camera names, tag families, frame ids. Non-empty, and none of
// whitespace, control characters, ',', '"', '\'', '/', '\\', '#'.
bool isValidName(std::string_view name);
// What isValidName requires, for error messages.
const char* validNameRule();

}  // namespace io_internal
}  // namespace visualloc
