// A strict, fast reader of this project's CSV files (internal to io).
//
// The files are simple: a header row, then rows of comma-separated fields
// without quoting (names never hold commas: io_internal::isValidName).
// Tolerated: CRLF line endings, a UTF-8 byte-order mark, spaces or tabs
// around a field, empty lines at the very end. Everything else that is odd
// (an empty line between rows, a wrong column count, a header that is not
// the expected one) throws InputError naming the file, the 1-based line and
// the column. The whole text is held at once; fields are views into it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace visualloc {
namespace io_internal {

class CsvReader {
 public:
  // Takes the whole text of a file and reads its header row; `path` is what
  // errors call the text (the file's path). Throws if the text is empty, or
  // has fewer than `expected_header.size()` header columns or other names in
  // them. With allow_extra_columns, more header columns may follow (their
  // names are extraNames()); otherwise the header must match exactly.
  CsvReader(std::string text, const std::string& path,
            const std::vector<std::string>& expected_header, bool allow_extra_columns = false);

  // Advances to the next data row; false at the end. Every row must have as
  // many fields as the header.
  bool nextRow();

  int line() const { return line_; }  // 1-based line of the current row
  std::size_t columnCount() const { return header_.size(); }
  const std::vector<std::string>& header() const { return header_; }
  std::vector<std::string> extraNames() const;
  std::string_view field(std::size_t column) const { return fields_[column]; }

  // Typed fields; each throws naming the file, line and column.
  std::int64_t int64Field(std::size_t column) const;    // exact, no double round trip
  int intField(std::size_t column) const;
  double finiteDoubleField(std::size_t column) const;   // NaN / inf are errors
  std::string nameField(std::size_t column) const;      // io_internal::isValidName
  std::string textField(std::size_t column) const;      // non-empty

  [[noreturn]] void fail(std::size_t column, const std::string& message) const;
  [[noreturn]] void failRow(const std::string& message) const;  // no column
  const std::string& path() const { return path_; }

 private:
  bool nextLine(std::string_view* line);
  void split(std::string_view line);

  std::string path_;
  std::string text_;
  std::size_t pos_ = 0;
  int line_ = 0;
  std::vector<std::string> header_;
  std::size_t fixed_columns_ = 0;
  std::vector<std::string_view> fields_;
};

}  // namespace io_internal
}  // namespace visualloc
