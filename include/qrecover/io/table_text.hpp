// The words and numbers of a table file's lines. A number in a table file is a finite decimal
// double or a non-negative integer; anything else is refused naming the file, line and token.
#pragma once

#include "qrecover/io/table_meta.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <vector>

namespace qrecover::io::detail {

/// The words of `text`, separated by blanks (spaces and tabs).
inline std::vector<std::string_view> split_blanks(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) {
      ++i;
    }
    const std::size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\t') {
      ++i;
    }
    if (i > start) {
      tokens.push_back(text.substr(start, i - start));
    }
  }
  return tokens;
}

/// Parses a finite double, the whole token; `what` names it in the error.
inline double parse_finite(std::string_view token, const std::filesystem::path& file,
                           std::size_t line, std::string_view what) {
  double value = 0.0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    fail(file, line, fmt::format("{}: '{}' is out of the range of a double", what, excerpt(token)));
  }
  if (ec != std::errc() || ptr != end) {
    fail(file, line, fmt::format("{}: '{}' is not a number", what, excerpt(token)));
  }
  if (!std::isfinite(value)) {
    fail(file, line, fmt::format("{}: '{}' is not a finite number", what, excerpt(token)));
  }
  return value;
}

/// Parses a non-negative integer, the whole token.
inline std::uint64_t parse_count(std::string_view token, const std::filesystem::path& file,
                                 std::size_t line, std::string_view what) {
  if (!token.empty() && token.front() == '-') {
    fail(file, line, fmt::format("{}: '{}' is negative", what, excerpt(token)));
  }
  std::uint64_t value = 0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    fail(file, line, fmt::format("{}: '{}' is too large", what, excerpt(token)));
  }
  if (ec != std::errc() || ptr != end) {
    fail(file, line, fmt::format("{}: '{}' is not a non-negative integer", what, excerpt(token)));
  }
  return value;
}

}  // namespace qrecover::io::detail
