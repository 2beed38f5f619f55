#include "io/csv_reader.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "io/text_format.h"
#include "visualloc/core/error.h"

namespace visualloc {
namespace io_internal {
namespace {

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return s.substr(b, e - b);
}

bool isBlank(std::string_view s) {
  for (const char c : s)
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return false;
  return true;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

CsvReader::CsvReader(std::string text, const std::string& path,
                     const std::vector<std::string>& expected, bool allow_extra_columns)
    : path_(path), text_(std::move(text)), fixed_columns_(expected.size()) {
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // UTF-8 byte-order mark
  std::string_view head;
  if (isBlank(std::string_view(text_).substr(pos_)) || !nextLine(&head))
    throw InputError(path_, 1, "", "empty file, expected the header '" + join(expected) + "'");
  split(head);
  for (const auto f : fields_) header_.emplace_back(f);
  const std::string want = join(expected) + (allow_extra_columns ? "[,extra...]" : "");
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i >= header_.size() || header_[i] != expected[i])
      throw InputError(path_, 1, expected[i],
                       "wrong header: expected '" + want + "', got '" + std::string(head) + "'");
  }
  if (!allow_extra_columns && header_.size() != expected.size())
    throw InputError(path_, 1, header_[expected.size()],
                     "wrong header: expected '" + want + "', got '" + std::string(head) + "'");
  for (std::size_t i = expected.size(); i < header_.size(); ++i) {
    if (header_[i].empty())
      throw InputError(path_, 1, "", "empty name of column " + std::to_string(i + 1));
    for (std::size_t j = 0; j < i; ++j)
      if (header_[j] == header_[i])
        throw InputError(path_, 1, header_[i], "duplicate column name");
  }
}

std::vector<std::string> CsvReader::extraNames() const {
  return std::vector<std::string>(header_.begin() + static_cast<std::ptrdiff_t>(fixed_columns_),
                                  header_.end());
}

bool CsvReader::nextLine(std::string_view* line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t nl = text_.find('\n', pos_);
  const std::size_t end = nl == std::string::npos ? text_.size() : nl;
  std::string_view l(text_.data() + pos_, end - pos_);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  pos_ = nl == std::string::npos ? text_.size() : nl + 1;
  ++line_;
  *line = l;
  return true;
}

void CsvReader::split(std::string_view line) {
  fields_.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields_.push_back(trim(line.substr(start)));
      return;
    }
    fields_.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

bool CsvReader::nextRow() {
  std::string_view l;
  if (!nextLine(&l)) return false;
  if (isBlank(l)) {
    // Empty lines are fine at the very end of the file, nowhere else.
    if (isBlank(std::string_view(text_).substr(pos_))) {
      pos_ = text_.size();
      return false;
    }
    failRow("empty line between rows");
  }
  split(l);
  if (fields_.size() != header_.size()) {
    const std::size_t col = std::min(fields_.size(), header_.size() - 1);
    throw InputError(path_, line_, header_[col],
                     "expected " + std::to_string(header_.size()) + " columns (" + join(header_) +
                         "), got " + std::to_string(fields_.size()));
  }
  return true;
}

void CsvReader::fail(std::size_t column, const std::string& message) const {
  throw InputError(path_, line_, header_[column],
                   "column " + std::to_string(column + 1) + ": " + message);
}

void CsvReader::failRow(const std::string& message) const {
  throw InputError(path_, line_, "", message);
}

std::int64_t CsvReader::int64Field(std::size_t c) const {
  std::int64_t v = 0;
  if (!parseInt64(fields_[c], &v))
    fail(c, "expected an integer (int64), got '" + std::string(fields_[c]) + "'");
  return v;
}

int CsvReader::intField(std::size_t c) const {
  int v = 0;
  if (!parseInt(fields_[c], &v))
    fail(c, "expected an integer, got '" + std::string(fields_[c]) + "'");
  return v;
}

double CsvReader::finiteDoubleField(std::size_t c) const {
  double v = 0.0;
  if (!parseDouble(fields_[c], &v))
    fail(c, "expected a number, got '" + std::string(fields_[c]) + "'");
  if (!std::isfinite(v)) fail(c, "expected a finite number, got '" + std::string(fields_[c]) + "'");
  return v;
}

std::string CsvReader::nameField(std::size_t c) const {
  if (!isValidName(fields_[c]))
    fail(c, std::string(validNameRule()) + ", got '" + std::string(fields_[c]) + "'");
  return std::string(fields_[c]);
}

std::string CsvReader::textField(std::size_t c) const {
  if (fields_[c].empty()) fail(c, "must not be empty");
  return std::string(fields_[c]);
}

}  // namespace io_internal
}  // namespace visualloc
