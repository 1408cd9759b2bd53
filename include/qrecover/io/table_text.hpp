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
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace qrecover::io::detail {

inline bool is_blank(char c) noexcept { return c == ' ' || c == '\t'; }

/// The words of `text`, separated by blanks (spaces and tabs).
inline std::vector<std::string_view> split_blanks(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_blank(text[i])) {
      ++i;
    }
    const std::size_t start = i;
    while (i < text.size() && !is_blank(text[i])) {
      ++i;
    }
    if (i > start) {
      tokens.push_back(text.substr(start, i - start));
    }
  }
  return tokens;
}

/// `text` without the blanks (spaces and tabs) around it.
inline std::string_view trim_blanks(std::string_view text) {
  while (!text.empty() && is_blank(text.front())) {
    text.remove_prefix(1);
  }
  while (!text.empty() && is_blank(text.back())) {
    text.remove_suffix(1);
  }
  return text;
}

/// Parses a finite double, the whole token, written as the saver writes it: its shortest form
/// that reads back to the same double (fmt's "{}"), so '5.', '.5', '05', '1e3' (for 1000) or
/// '0.10' are refused; `what` names it in the error.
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
  if (const std::string shortest = fmt::format("{}", value); shortest != token) {
    fail(file, line,
         fmt::format("{}: '{}' is not written as the saver writes numbers (its shortest form, "
                     "'{}')",
                     what, excerpt(token), shortest));
  }
  return value;
}

/// Parses a non-negative integer of at most `max`, the whole token, in plain decimal without
/// leading zeros (as the saver writes it).
inline std::uint64_t parse_count(std::string_view token, const std::filesystem::path& file,
                                 std::size_t line, std::string_view what,
                                 std::uint64_t max = table_file_max_count) {
  if (!token.empty() && token.front() == '-') {
    fail(file, line, fmt::format("{}: '{}' is negative", what, excerpt(token)));
  }
  std::uint64_t value = 0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == end && value > max)) {
    fail(file, line, fmt::format("{}: '{}' is too large (at most {})", what, excerpt(token), max));
  }
  if (ec != std::errc() || ptr != end) {
    fail(file, line, fmt::format("{}: '{}' is not a non-negative integer", what, excerpt(token)));
  }
  if (token.size() > 1 && token.front() == '0') {
    fail(file, line,
         fmt::format("{}: '{}' has a leading zero (the saver writes {})", what, excerpt(token),
                     value));
  }
  return value;
}

}  // namespace qrecover::io::detail
