// The frame of a table file, checked before any record is read: the first line says what the
// file is, the lines hold only printable text, the checksum line comes last and covers every
// byte before it. Steps 1 to 3 of parse_table (table_reader.hpp).
#pragma once

#include "qrecover/io/crc32.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace qrecover::io::detail {

/// 1. The first line says what the file is; nothing else is read from a file that is not ours.
inline void check_first_line(std::string_view text, const std::filesystem::path& file) {
  if (text.empty()) {
    fail(file, 0, "the file is empty (0 bytes): not a Q-table file");
  }
  if (text.size() > table_file_max_bytes) {
    fail(file, 0, fmt::format("the file is larger than {} bytes", table_file_max_bytes));
  }

  const std::string_view first_line = text.substr(0, text.find('\n'));
  const std::string_view magic_prefix = "qrecover-qtable ";
  if (first_line.substr(0, magic_prefix.size()) != magic_prefix) {
    fail(file, 1,
         fmt::format("not a qrecover Q-table file: the first line should be '{} {}', found '{}'",
                     table_file_magic, table_file_format_version, excerpt(first_line)));
  }
  {
    const std::string_view version_text = first_line.substr(magic_prefix.size());
    std::uint64_t version = 0;
    const char* const end = version_text.data() + version_text.size();
    const auto [ptr, ec] = std::from_chars(version_text.data(), end, version);
    if (ec != std::errc() || ptr != end || (version_text.size() > 1 && version_text[0] == '0')) {
      fail(file, 1,
           fmt::format("format version '{}' is not an integer in plain decimal",
                       excerpt(version_text)));
    }
    if (version != static_cast<std::uint64_t>(table_file_format_version)) {
      fail(file, 1,
           fmt::format("unsupported format version {}: this library ({}) reads version {}", version,
                       version_string, table_file_format_version));
    }
  }
}

/// The lines of a text one at a time, numbered from 1, without holding them: a file of blank
/// lines must not cost a pointer a line. As split at '\n'; a last line without one counts.
class LineCursor {
public:
  explicit LineCursor(std::string_view text) noexcept : text_(text) {}

  /// The next line into `line`; false after the last.
  bool next(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) {
      return false;
    }
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  /// The number of the line next() gave last (1-based).
  std::size_t number() const noexcept { return number_; }

private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

/// What checking the lines found: how many there are, and whether the last one ends.
struct Lines {
  std::size_t count = 0;
  bool ends_with_newline = false;
};

/// 2. The lines; only printable ASCII and tabs belong in a table file.
inline Lines check_lines(std::string_view text, const std::filesystem::path& file) {
  Lines out;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++out.count;
      line_start = i + 1;
      continue;
    }
    const std::size_t line = out.count + 1;
    if (i - line_start >= table_file_max_line_bytes) {
      fail(file, line, fmt::format("line is longer than {} bytes", table_file_max_line_bytes));
    }
    if (c == '\r') {
      fail(file, line,
           "carriage return (CR) byte: the file has Windows line endings or was damaged");
    }
    if ((c < 0x20 && c != '\t') || c >= 0x7f) {
      fail(file, line,
           fmt::format("binary byte 0x{:02x} at byte offset {}: a table file is plain text", c, i));
    }
  }
  out.ends_with_newline = line_start == text.size();
  if (!out.ends_with_newline) {
    ++out.count;
  }
  return out;
}

/// The checksum line: the first line that starts with "crc32:" (0 and empty when none).
struct ChecksumLine {
  std::size_t number = 0;
  std::string_view text;
};

inline ChecksumLine find_checksum_line(std::string_view text) noexcept {
  std::string_view line;
  for (LineCursor cursor(text); cursor.next(line);) {
    if (line.substr(0, 6) == "crc32:") {
      return ChecksumLine{cursor.number(), line};
    }
  }
  return ChecksumLine{};
}

/// 3. The checksum line comes last and covers every byte before it; returns its number.
inline std::size_t check_checksum(std::string_view text, const Lines& split,
                                  const std::filesystem::path& file) {
  const auto [crc_line, crc_text] = find_checksum_line(text);
  if (crc_line == 0) {
    fail(file, split.count,
         split.ends_with_newline
             ? "truncated: the file ends without its checksum line 'crc32: ...'"
             : "truncated: the file ends in the middle of a line, without its checksum line");
  }
  const auto crc_end = static_cast<std::size_t>(crc_text.data() - text.data()) + crc_text.size();
  if (crc_line != split.count) {
    fail(file, crc_line + 1,
         fmt::format("trailing data after the checksum line (line {}): {} more bytes", crc_line,
                     text.size() - (crc_end + 1)));
  }
  if (!split.ends_with_newline) {
    fail(file, crc_line, "truncated: the checksum line has no line end");
  }
  std::uint32_t stored_crc = 0;
  {
    const std::string_view digits = crc_text.substr(6);
    bool ok = digits.size() == 9 && digits.front() == ' ';
    for (std::size_t i = 1; ok && i < digits.size(); ++i) {
      const char c = digits[i];
      ok = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
    }
    if (!ok) {
      fail(file, crc_line,
           fmt::format("malformed checksum line '{}': expected 'crc32: ' and 8 lowercase hex "
                       "digits",
                       excerpt(crc_text)));
    }
    std::from_chars(digits.data() + 1, digits.data() + digits.size(), stored_crc, 16);
  }
  const std::string_view body =
      text.substr(0, static_cast<std::size_t>(crc_text.data() - text.data()));
  const std::uint32_t actual_crc = crc32(body);
  if (actual_crc != stored_crc) {
    fail(file, crc_line,
         fmt::format("checksum mismatch: the file says {:08x}, its contents give {:08x} (the file "
                     "is damaged or was edited by hand)",
                     stored_crc, actual_crc));
  }

  return crc_line;
}

}  // namespace qrecover::io::detail
