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
    return line == 0 ? fmt::format("{}: {}", file.string(), cause)
                     : fmt::format("{}:{}: {}", file.string(), line, cause);
  }
  std::filesystem::path file_;
  std::size_t line_;
  std::string cause_;
};

}  // namespace qrecover::io
