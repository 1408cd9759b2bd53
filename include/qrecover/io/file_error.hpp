// The error every file operation of qrecover/io throws: the file, the line when one is at fault,
// and the cause.
#pragma once

#include "qrecover/error.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>

namespace qrecover::io {

/// A file name fit to print: as it is, unless it holds a control byte (a newline could forge a
/// line of output), then quoted the way shells do: $'a\nb'.
inline std::string quoted_name(const std::filesystem::path& file) {
  const std::string& name = file.native();
  bool plain = true;
  for (const char c : name) {
    plain = plain && static_cast<unsigned char>(c) >= 0x20 && c != 0x7f;
  }
  if (plain) {
    return name;
  }
  std::string out = "$'";
  for (const char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\'' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte == 0x7f) {
      out += fmt::format("\\x{:02x}", byte);
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// A file could not be read, written or understood. what() is "FILE:LINE: cause", or
/// "FILE: cause" when no single line is at fault (line() == 0).
class FileError : public Error {
public:
  FileError(std::filesystem::path file, std::size_t line, std::string cause)
      : Error(describe(file, line, cause)),
        file_(std::move(file)),
        line_(line),
        cause_(std::move(cause)) {}

  const std::filesystem::path& file() const noexcept { return file_; }
  /// 1-based line number, 0 when the error is not about one line.
  std::size_t line() const noexcept { return line_; }
  /// The message without the file and line.
  const std::string& cause() const noexcept { return cause_; }

private:
  static std::string describe(const std::filesystem::path& file, std::size_t line,
                              const std::string& cause) {
    return line == 0 ? fmt::format("{}: {}", quoted_name(file), cause)
                     : fmt::format("{}:{}: {}", quoted_name(file), line, cause);
  }
  std::filesystem::path file_;
  std::size_t line_;
  std::string cause_;
};

}  // namespace qrecover::io
