// Q-table files: a versioned, checksummed text format, a loader that validates every byte of
// it, and atomic saves. The format is described in docs/reliability.md; in short:
//
//   qrecover-qtable 1
//   # comment lines start with '#'
//   library_version: 0.1.0
//   config: optimized
//   training_episodes: 120
//   states: 10
//   actions: 9
//   hyperparameter gamma: 0.5          (any number, free-form values)
//   bin_edges_rad: -0.3490658503988659 ... (may be empty)
//   action 0: 0.2 -0.8726646259971648   (linear m/s, angular rad/s; one line per action)
//   q 0: 0 -1.5 ...                     (one line per state, one value per action)
//   visits 0: 0 3 ...                   (one line per state, one count per action)
//   crc32: 0123abcd                     (CRC-32 of every byte before this line)
//
// Doubles are written in their shortest round-trip form, so save -> load is bit-exact.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/crc32.hpp"
#include "qrecover/table/q_table.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace qrecover::io {

/// A table file is missing, unreadable, malformed, corrupted or does not fit the running
/// configuration. what() names the file, the line (when one is at fault) and the cause.
class TableFileError : public FileError {
public:
  using FileError::FileError;
};

inline constexpr std::string_view table_file_magic = "qrecover-qtable";
inline constexpr int table_file_format_version = 1;
/// Longer lines are refused before anything is parsed (room for ~40000 actions per row).
inline constexpr std::size_t table_file_max_line_bytes = std::size_t{1} << 20;
inline constexpr std::size_t table_file_max_bytes = std::size_t{1} << 30;

/// What a table means: enough to refuse a table learnt under another configuration.
struct TableMeta {
  std::string config_name;            ///< e.g. "optimized"
  std::vector<double> bin_edges_rad;  ///< combined-angle bin edges; empty if not an edge binner
  std::size_t state_count = 0;        ///< 0 when saving: take it from the table
  std::size_t action_count = 0;       ///< 0 when saving: take it from the table
  std::vector<VelocityCommand> actions;
  /// Free-form settings, e.g. {"gamma", "0.5"}; names are [A-Za-z0-9_.-]+.
  std::vector<std::pair<std::string, std::string>> hyperparameters;
  std::size_t training_episodes = 0;
  /// Set by load_table to the version that wrote the file; save_table writes the running one.
  std::string library_version;
};

using DynamicTable = QTable<Dynamic, Dynamic>;

struct LoadedTable {
  TableMeta meta;
  DynamicTable table;
};

namespace detail {

[[noreturn]] inline void fail(const std::filesystem::path& file, std::size_t line,
                              std::string cause) {
  throw TableFileError(file, line, std::move(cause));
}

/// A short, printable excerpt of untrusted text for an error message.
inline std::string excerpt(std::string_view text, std::size_t max_chars = 40) {
  std::string out;
  for (const char c : text.substr(0, max_chars)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += fmt::format("\\x{:02x}", u);
    }
  }
  if (text.size() > max_chars) {
    out += "...";
  }
  return out;
}

inline bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

inline bool is_valid_name(std::string_view name) {
  if (name.empty()) {
    return false;
  }
  for (const char c : name) {
    if (!is_name_char(c)) {
      return false;
    }
  }
  return true;
}

/// A value that survives the round trip through one line: printable ASCII, no surrounding
/// blanks (they would be indistinguishable from the separator).
inline bool is_valid_text_value(std::string_view value) {
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      return false;
    }
  }
  return value.empty() || (value.front() != ' ' && value.back() != ' ');
}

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
  std::uint64_t value = 0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (!token.empty() && token.front() == '-') {
    fail(file, line, fmt::format("{}: '{}' is negative", what, excerpt(token)));
  }
  if (ec == std::errc::result_out_of_range) {
    fail(file, line, fmt::format("{}: '{}' is too large", what, excerpt(token)));
  }
  if (ec != std::errc() || ptr != end) {
    fail(file, line, fmt::format("{}: '{}' is not a non-negative integer", what, excerpt(token)));
  }
  return value;
}

template <class Out>
void append_doubles(Out& out, const double* first, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    fmt::format_to(std::back_inserter(out), i == 0 ? "{}" : " {}", first[i]);
  }
}

struct LineRecord {
  std::size_t line = 0;
  std::string_view value;
};

/// The lines of a file body, by key, with their line numbers for messages and duplicates.
struct Records {
  std::map<std::string_view, LineRecord> scalars;
  std::map<std::string_view, LineRecord> hyperparameters;
  std::vector<std::pair<std::string_view, LineRecord>> hyperparameter_order;
  std::map<std::uint64_t, LineRecord> actions;
  std::map<std::uint64_t, LineRecord> q_rows;
  std::map<std::uint64_t, LineRecord> visit_rows;
};

inline constexpr std::string_view scalar_keys[] = {
    "library_version", "config", "training_episodes", "states", "actions", "bin_edges_rad"};

inline bool is_scalar_key(std::string_view key) {
  for (const std::string_view k : scalar_keys) {
    if (k == key) {
      return true;
    }
  }
  return false;
}

inline void read_record(std::string_view text, std::size_t line, const std::filesystem::path& file,
                        Records& records) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    fail(file, line, fmt::format("expected 'key: value', found '{}'", excerpt(text)));
  }
  const std::string_view key = text.substr(0, colon);
  std::string_view value = text.substr(colon + 1);
  if (!value.empty()) {
    if (value.front() != ' ') {
      fail(file, line, fmt::format("expected a space after '{}:'", excerpt(key)));
    }
    value.remove_prefix(1);
  }
  const std::size_t space = key.find(' ');
  const std::string_view word = key.substr(0, space);
  const std::string_view argument =
      space == std::string_view::npos ? std::string_view() : key.substr(space + 1);

  auto insert_unique = [&](auto& map, auto map_key, std::string_view shown_key) {
    const auto [it, inserted] = map.emplace(map_key, LineRecord{line, value});
    if (!inserted) {
      fail(file, line,
           fmt::format("duplicate key '{}' (first given on line {})", excerpt(shown_key),
                       it->second.line));
    }
  };
  auto index_of = [&](std::string_view what) {
    if (argument.empty()) {
      fail(file, line, fmt::format("key '{}' needs an index, e.g. '{} 0:'", word, word));
    }
    return parse_count(argument, file, line, fmt::format("{} index", what));
  };

  if (is_scalar_key(word)) {
    if (!argument.empty()) {
      fail(file, line, fmt::format("unknown key '{}'", excerpt(key)));
    }
    insert_unique(records.scalars, word, key);
  } else if (word == "hyperparameter") {
    if (!is_valid_name(argument)) {
      fail(file, line,
           fmt::format("hyperparameter name '{}' must be non-empty and use only A-Z a-z 0-9 _ . -",
                       excerpt(argument)));
    }
    insert_unique(records.hyperparameters, argument, key);
    records.hyperparameter_order.emplace_back(argument, LineRecord{line, value});
  } else if (word == "action") {
    insert_unique(records.actions, index_of("action"), key);
  } else if (word == "q") {
    insert_unique(records.q_rows, index_of("state"), key);
  } else if (word == "visits") {
    insert_unique(records.visit_rows, index_of("state"), key);
  } else {
    fail(file, line, fmt::format("unknown key '{}'", excerpt(key)));
  }
}

inline const LineRecord& require_scalar(const Records& records, std::string_view key,
                                        const std::filesystem::path& file) {
  const auto it = records.scalars.find(key);
  if (it == records.scalars.end()) {
    fail(file, 0, fmt::format("missing line '{}: ...'", key));
  }
  return it->second;
}

/// Checks that an indexed group holds exactly the indices 0 .. count-1.
inline void require_rows(const std::map<std::uint64_t, LineRecord>& rows, std::uint64_t count,
                         std::string_view key, std::string_view count_key,
                         const std::filesystem::path& file) {
  for (const auto& [index, record] : rows) {
    if (index >= count) {
      fail(file, record.line,
           fmt::format("'{} {}' is out of range: the file declares {}: {}", key, index, count_key,
                       count));
    }
  }
  if (rows.size() != count) {  // indices are unique and < count, so some are missing
    std::uint64_t expected = 0;
    for (const auto& entry : rows) {
      if (entry.first != expected) {
        break;
      }
      ++expected;
    }
    fail(file, 0,
         fmt::format("missing line '{} {}: ...' (the file declares {}: {})", key, expected,
                     count_key, count));
  }
}

inline void validate_meta_for_save(const TableMeta& meta, std::size_t states, std::size_t actions,
                                   const std::filesystem::path& file) {
  auto refuse = [&](const std::string& cause) {
    fail(file, 0, fmt::format("refusing to save: {}; the existing file is unchanged", cause));
  };
  if (meta.config_name.empty() || !is_valid_text_value(meta.config_name)) {
    refuse(
        fmt::format("TableMeta.config_name '{}' must be non-empty printable ASCII without "
                    "surrounding blanks",
                    excerpt(meta.config_name)));
  }
  if (meta.state_count != 0 && meta.state_count != states) {
    refuse(fmt::format("TableMeta.state_count = {} but the table has {} states", meta.state_count,
                       states));
  }
  if (meta.action_count != 0 && meta.action_count != actions) {
    refuse(fmt::format("TableMeta.action_count = {} but the table has {} actions",
                       meta.action_count, actions));
  }
  if (meta.actions.size() != actions) {
    refuse(fmt::format("TableMeta.actions has {} entries but the table has {} actions",
                       meta.actions.size(), actions));
  }
  for (std::size_t i = 0; i < meta.actions.size(); ++i) {
    if (!std::isfinite(meta.actions[i].linear) || !std::isfinite(meta.actions[i].angular)) {
      refuse(fmt::format("TableMeta.actions[{}] = ({}, {}) is not finite", i,
                         meta.actions[i].linear, meta.actions[i].angular));
    }
  }
  for (std::size_t i = 0; i < meta.bin_edges_rad.size(); ++i) {
    const double edge = meta.bin_edges_rad[i];
    if (!std::isfinite(edge) || (i > 0 && !(edge > meta.bin_edges_rad[i - 1]))) {
      refuse(
          fmt::format("TableMeta.bin_edges_rad[{}] = {} must be finite and greater than the "
                      "edge before it",
                      i, edge));
    }
  }
  if (!meta.bin_edges_rad.empty() && states % (meta.bin_edges_rad.size() + 1) != 0) {
    refuse(fmt::format("{} states are not a multiple of the {} angle bins that {} bin edges make",
                       states, meta.bin_edges_rad.size() + 1, meta.bin_edges_rad.size()));
  }
  for (std::size_t i = 0; i < meta.hyperparameters.size(); ++i) {
    const auto& [name, value] = meta.hyperparameters[i];
    if (!is_valid_name(name)) {
      refuse(
          fmt::format("hyperparameter name '{}' must be non-empty and use only A-Z a-z 0-9 "
                      "_ . -",
                      excerpt(name)));
    }
    if (!is_valid_text_value(value)) {
      refuse(
          fmt::format("hyperparameter {} = '{}' must be printable ASCII without surrounding "
                      "blanks",
                      name, excerpt(value)));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (meta.hyperparameters[j].first == name) {
        refuse(fmt::format("hyperparameter '{}' is given twice", name));
      }
    }
  }
}

}  // namespace detail

/// The file's text for `table` and `meta` (what save_table writes). Throws TableFileError,
/// naming `file` in the message, if the meta does not describe the table or a value is not
/// finite: a file that would not load is never written.
template <class Table>
std::string format_table(const TableMeta& meta, const Table& table,
                         const std::filesystem::path& file = "(table text)") {
  const std::size_t states = table.states();
  const std::size_t actions = table.actions();
  detail::validate_meta_for_save(meta, states, actions, file);

  fmt::memory_buffer out;
  auto put = [&out](auto&&... args) {
    fmt::format_to(std::back_inserter(out), std::forward<decltype(args)>(args)...);
  };
  put("{} {}\n", table_file_magic, table_file_format_version);
  put("# A qrecover Q table. Any edit needs a new last line (CRC-32 of every byte before it):\n");
  put("# see docs/reliability.md, \"Recovering a table by hand\".\n");
  put("library_version: {}\n", version_string);
  put("config: {}\n", meta.config_name);
  put("training_episodes: {}\n", meta.training_episodes);
  put("states: {}\n", states);
  put("actions: {}\n", actions);
  for (const auto& [name, value] : meta.hyperparameters) {
    put("hyperparameter {}: {}\n", name, value);
  }
  put("# combined-angle bin edges, rad: angle bin = number of edges <= angle\n");
  put("bin_edges_rad:");
  for (const double edge : meta.bin_edges_rad) {
    put(" {}", edge);
  }
  put("\n# action A: linear m/s, angular rad/s\n");
  for (std::size_t a = 0; a < actions; ++a) {
    put("action {}: {} {}\n", a, meta.actions[a].linear, meta.actions[a].angular);
  }
  put("# q S: Q(S, A) for A = 0 .. {}\n", actions - 1);
  for (std::size_t s = 0; s < states; ++s) {
    put("q {}:", s);
    for (std::size_t a = 0; a < actions; ++a) {
      const double v = table.value(s, a);
      if (!std::isfinite(v)) {
        detail::fail(file, 0,
                     fmt::format("refusing to save: Q({}, {}) = {} is not finite; the existing "
                                 "file is unchanged",
                                 s, a, v));
      }
      put(" {}", v);
    }
    put("\n");
  }
  put("# visits S: updates of (S, A) for A = 0 .. {}\n", actions - 1);
  for (std::size_t s = 0; s < states; ++s) {
    put("visits {}:", s);
    for (std::size_t a = 0; a < actions; ++a) {
      put(" {}", table.visits(s, a));
    }
    put("\n");
  }
  const std::string_view body(out.data(), out.size());
  put("crc32: {:08x}\n", crc32(body));
  return fmt::to_string(out);
}

/// Parses and validates a whole table file held in memory; `file` only names it in errors.
inline LoadedTable parse_table(std::string_view text, const std::filesystem::path& file) {
  using detail::excerpt;
  using detail::fail;
  if (text.empty()) {
    fail(file, 0, "the file is empty (0 bytes): not a Q-table file");
  }
  if (text.size() > table_file_max_bytes) {
    fail(file, 0, fmt::format("the file is larger than {} bytes", table_file_max_bytes));
  }

  // 1. The header line says what the file is; nothing else is read from a file that is not ours.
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
    if (ec != std::errc() || ptr != end) {
      fail(file, 1, fmt::format("format version '{}' is not an integer", excerpt(version_text)));
    }
    if (version != static_cast<std::uint64_t>(table_file_format_version)) {
      fail(file, 1,
           fmt::format("unsupported format version {}: this library ({}) reads version {}", version,
                       version_string, table_file_format_version));
    }
  }

  // 2. Split into lines; only printable ASCII and tabs belong in a table file.
  std::vector<std::string_view> lines;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      lines.push_back(text.substr(line_start, i - line_start));
      line_start = i + 1;
      continue;
    }
    const std::size_t line = lines.size() + 1;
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
  const bool ends_with_newline = line_start == text.size();
  if (!ends_with_newline) {
    lines.push_back(text.substr(line_start));
  }

  // 3. The checksum line comes last and covers every byte before it.
  std::size_t crc_index = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].substr(0, 6) == "crc32:") {
      crc_index = i;
      break;
    }
  }
  if (crc_index == lines.size()) {
    fail(file, lines.size(),
         ends_with_newline
             ? "truncated: the file ends without its checksum line 'crc32: ...'"
             : "truncated: the file ends in the middle of a line, without its checksum line");
  }
  if (crc_index + 1 != lines.size()) {
    fail(file, crc_index + 2,
         fmt::format(
             "trailing data after the checksum line (line {}): {} more bytes", crc_index + 1,
             text.size() - static_cast<std::size_t>(lines[crc_index + 1].data() - text.data())));
  }
  const std::size_t crc_line = crc_index + 1;
  const std::string_view crc_text = lines[crc_index];
  if (!ends_with_newline) {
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

  // 4. The records, each known key exactly once.
  detail::Records records;
  for (std::size_t i = 1; i < crc_index; ++i) {
    const std::string_view line = lines[i];
    if (line.empty() || line.front() == '#') {
      continue;
    }
    detail::read_record(line, i + 1, file, records);
  }

  LoadedTable loaded{TableMeta{}, DynamicTable(1, 1)};
  TableMeta& meta = loaded.meta;
  {
    const auto& r = detail::require_scalar(records, "library_version", file);
    if (r.value.empty() || !detail::is_valid_text_value(r.value)) {
      fail(file, r.line, "library_version must be non-empty");
    }
    meta.library_version = std::string(r.value);
  }
  {
    const auto& r = detail::require_scalar(records, "config", file);
    if (r.value.empty() || !detail::is_valid_text_value(r.value)) {
      fail(file, r.line, "config name must be non-empty, without surrounding blanks");
    }
    meta.config_name = std::string(r.value);
  }
  {
    const auto& r = detail::require_scalar(records, "training_episodes", file);
    meta.training_episodes =
        static_cast<std::size_t>(detail::parse_count(r.value, file, r.line, "training_episodes"));
  }
  const auto& states_record = detail::require_scalar(records, "states", file);
  const std::uint64_t states =
      detail::parse_count(states_record.value, file, states_record.line, "states");
  const auto& actions_record = detail::require_scalar(records, "actions", file);
  const std::uint64_t actions =
      detail::parse_count(actions_record.value, file, actions_record.line, "actions");
  if (states == 0) {
    fail(file, states_record.line, "states must be >= 1");
  }
  if (actions == 0) {
    fail(file, actions_record.line, "actions must be >= 1");
  }
  // Every row must be present before anything is sized from these counts.
  detail::require_rows(records.actions, actions, "action", "actions", file);
  detail::require_rows(records.q_rows, states, "q", "states", file);
  detail::require_rows(records.visit_rows, states, "visits", "states", file);
  meta.state_count = static_cast<std::size_t>(states);
  meta.action_count = static_cast<std::size_t>(actions);

  {
    const auto& r = detail::require_scalar(records, "bin_edges_rad", file);
    for (const std::string_view token : detail::split_blanks(r.value)) {
      const std::size_t i = meta.bin_edges_rad.size();
      const double edge = detail::parse_finite(token, file, r.line, fmt::format("bin edge {}", i));
      if (i > 0 && !(edge > meta.bin_edges_rad[i - 1])) {
        fail(file, r.line,
             fmt::format("bin edge {} = {} is not greater than edge {} = {}: edges must be "
                         "strictly increasing",
                         i, edge, i - 1, meta.bin_edges_rad[i - 1]));
      }
      meta.bin_edges_rad.push_back(edge);
    }
    if (!meta.bin_edges_rad.empty() && states % (meta.bin_edges_rad.size() + 1) != 0) {
      fail(file, r.line,
           fmt::format("{} bin edges make {} angle bins, but states: {} is not a multiple of it",
                       meta.bin_edges_rad.size(), meta.bin_edges_rad.size() + 1, states));
    }
  }
  for (const auto& [name, record] : records.hyperparameter_order) {
    if (!detail::is_valid_text_value(record.value)) {
      fail(file, record.line, fmt::format("hyperparameter {} has surrounding blanks", name));
    }
    meta.hyperparameters.emplace_back(std::string(name), std::string(record.value));
  }
  for (const auto& [index, record] : records.actions) {
    const auto tokens = detail::split_blanks(record.value);
    if (tokens.size() != 2) {
      fail(file, record.line,
           fmt::format("action {}: expected 2 numbers (linear m/s, angular rad/s), found {}", index,
                       tokens.size()));
    }
    meta.actions.push_back(VelocityCommand{
        detail::parse_finite(tokens[0], file, record.line, fmt::format("action {} linear", index)),
        detail::parse_finite(tokens[1], file, record.line,
                             fmt::format("action {} angular", index))});
  }

  // Rows: count the numbers on every line first, so a bad count never sizes an allocation.
  std::vector<std::vector<std::string_view>> q_tokens;
  std::vector<std::vector<std::string_view>> visit_tokens;
  q_tokens.reserve(records.q_rows.size());
  visit_tokens.reserve(records.visit_rows.size());
  auto collect = [&](const std::map<std::uint64_t, detail::LineRecord>& rows, std::string_view key,
                     std::string_view what, std::vector<std::vector<std::string_view>>& out) {
    for (const auto& [index, record] : rows) {
      out.push_back(detail::split_blanks(record.value));
      if (out.back().size() != actions) {
        fail(file, record.line,
             fmt::format("{} {}: expected {} {} (actions: {}), found {}", key, index, actions, what,
                         actions, out.back().size()));
      }
    }
  };
  collect(records.q_rows, "q", "values", q_tokens);
  collect(records.visit_rows, "visits", "counts", visit_tokens);

  loaded.table = DynamicTable(meta.state_count, meta.action_count);
  for (std::size_t s = 0; s < meta.state_count; ++s) {
    const std::size_t q_line = records.q_rows.at(s).line;
    const std::size_t visits_line = records.visit_rows.at(s).line;
    for (std::size_t a = 0; a < meta.action_count; ++a) {
      loaded.table.set_value(
          s, a, detail::parse_finite(q_tokens[s][a], file, q_line, fmt::format("Q({}, {})", s, a)));
      loaded.table.set_visits(s, a,
                              detail::parse_count(visit_tokens[s][a], file, visits_line,
                                                  fmt::format("visit count ({}, {})", s, a)));
    }
  }
  return loaded;
}

/// Reads and validates a table file. Throws TableFileError naming the file, the line and the
/// cause; the file is only read.
inline LoadedTable load_table(const std::filesystem::path& file) {
  std::string text;
  try {
    text = read_file(file, table_file_max_bytes);
  } catch (const TableFileError&) {
    throw;
  } catch (const FileError& e) {
    throw TableFileError(e.file(), e.line(), e.cause());
  }
  return parse_table(text, file);
}

/// Saves atomically: after a crash at any instant `file` holds the old table or the new one.
/// Throws TableFileError (with the system's reason, e.g. "No space left on device"); then
/// `file` is exactly as it was.
template <class Table>
void save_table(const std::filesystem::path& file, const TableMeta& meta, const Table& table) {
  const std::string text = format_table(meta, table, file);
  try {
    write_file_atomically(file, text);
  } catch (const TableFileError&) {
    throw;
  } catch (const FileError& e) {
    throw TableFileError(e.file(), e.line(), e.cause());
  }
}

namespace detail {
inline std::string show_action(const VelocityCommand& c) {
  return fmt::format("({} m/s, {} rad/s)", c.linear, c.angular);
}
}  // namespace detail

/// Every difference between a file's meta and the running configuration that makes the
/// table mean something else: state and action counts, bin edges, actions, config name.
/// Empty when compatible. Hyperparameters are not compared (see compatibility_notes).
inline std::vector<std::string> incompatibilities(const TableMeta& in_file,
                                                  const TableMeta& running) {
  std::vector<std::string> out;
  if (in_file.config_name != running.config_name) {
    out.push_back(fmt::format("the file was trained with config '{}', the running config is '{}'",
                              in_file.config_name, running.config_name));
  }
  if (in_file.state_count != running.state_count) {
    out.push_back(fmt::format("the file has {} states, the running config {}", in_file.state_count,
                              running.state_count));
  }
  if (in_file.action_count != running.action_count) {
    out.push_back(fmt::format("the file has {} actions, the running config {}",
                              in_file.action_count, running.action_count));
  }
  if (in_file.bin_edges_rad.size() != running.bin_edges_rad.size()) {
    out.push_back(fmt::format("the file has {} bin edges, the running config {}",
                              in_file.bin_edges_rad.size(), running.bin_edges_rad.size()));
  } else {
    for (std::size_t i = 0; i < in_file.bin_edges_rad.size(); ++i) {
      if (in_file.bin_edges_rad[i] != running.bin_edges_rad[i]) {
        out.push_back(fmt::format("bin edge {} is {} rad in the file, {} rad in the running config",
                                  i, in_file.bin_edges_rad[i], running.bin_edges_rad[i]));
        break;
      }
    }
  }
  if (in_file.actions.size() == running.actions.size()) {
    for (std::size_t i = 0; i < in_file.actions.size(); ++i) {
      if (in_file.actions[i] != running.actions[i]) {
        out.push_back(fmt::format("action {} is {} in the file, {} in the running config", i,
                                  detail::show_action(in_file.actions[i]),
                                  detail::show_action(running.actions[i])));
        break;
      }
    }
  } else if (in_file.action_count == running.action_count) {
    out.push_back(fmt::format("the file lists {} actions, the running config {}",
                              in_file.actions.size(), running.actions.size()));
  }
  return out;
}

/// Differences worth a warning that do not change what the table means: hyperparameters
/// (a continued run may tune them) and the library version that wrote the file.
inline std::vector<std::string> compatibility_notes(const TableMeta& in_file,
                                                    const TableMeta& running) {
  std::vector<std::string> out;
  for (const auto& [name, value] : in_file.hyperparameters) {
    bool found = false;
    for (const auto& [running_name, running_value] : running.hyperparameters) {
      if (running_name == name) {
        found = true;
        if (running_value != value) {
          out.push_back(fmt::format("hyperparameter {} was {} in the file, is {} now", name, value,
                                    running_value));
        }
      }
    }
    if (!found) {
      out.push_back(fmt::format("hyperparameter {} = {} in the file is not set now", name, value));
    }
  }
  for (const auto& [name, value] : running.hyperparameters) {
    bool found = false;
    for (const auto& entry : in_file.hyperparameters) {
      found = found || entry.first == name;
    }
    if (!found) {
      out.push_back(fmt::format("hyperparameter {} = {} is new (not in the file)", name, value));
    }
  }
  if (!in_file.library_version.empty() && in_file.library_version != version_string) {
    out.push_back(fmt::format("the file was written by qrecover {}, this is {}",
                              in_file.library_version, version_string));
  }
  return out;
}

/// Throws TableFileError naming `file` and every difference unless the table in the file
/// means the same as the running configuration's (see incompatibilities()).
inline void require_compatible(const TableMeta& in_file, const TableMeta& running,
                               const std::filesystem::path& file) {
  const std::vector<std::string> problems = incompatibilities(in_file, running);
  if (!problems.empty()) {
    std::string cause = "the table does not fit the running configuration: ";
    for (std::size_t i = 0; i < problems.size(); ++i) {
      cause += (i == 0 ? "" : "; ") + problems[i];
    }
    detail::fail(file, 0, std::move(cause));
  }
}

namespace detail {
template <class B, class = void>
struct has_edges : std::false_type {};
template <class B>
struct has_edges<B, std::void_t<decltype(std::declval<const B&>().edges())>> : std::true_type {};
template <class B, class = void>
struct has_outer : std::false_type {};
template <class B>
struct has_outer<B, std::void_t<decltype(std::declval<const B&>().outer())>> : std::true_type {};
template <class B, class = void>
struct has_uniform_edges : std::false_type {};
template <class B>
struct has_uniform_edges<B, std::void_t<decltype(std::declval<const B&>().edge(std::size_t{1}))>>
    : std::true_type {};
template <class E, class = void>
struct has_binner : std::false_type {};
template <class E>
struct has_binner<E, std::void_t<decltype(std::declval<const E&>().binner())>> : std::true_type {};
}  // namespace detail

/// The combined-angle bin edges of a binner: EdgeBinner, UniformBinner, or the outer (angle)
/// dimension of a ProductBinner. Empty for a binner with no edges to show.
template <class Binner>
std::vector<double> bin_edges_of(const Binner& binner) {
  if constexpr (detail::has_edges<Binner>::value) {
    return std::vector<double>(binner.edges().begin(), binner.edges().end());
  } else if constexpr (detail::has_outer<Binner>::value) {
    return bin_edges_of(binner.outer());
  } else if constexpr (detail::has_uniform_edges<Binner>::value) {
    std::vector<double> edges;
    for (std::size_t k = 1; k < binner.bin_count(); ++k) {
      edges.push_back(binner.edge(k));
    }
    return edges;
  } else {
    return {};
  }
}

/// The meta of a trainer's table (counts, bin edges, actions, training episodes), as the
/// running configuration for require_compatible() and for save_table().
template <class TrainerT>
TableMeta make_table_meta(const TrainerT& trainer, std::string config_name,
                          std::vector<std::pair<std::string, std::string>> hyperparameters = {}) {
  TableMeta meta;
  meta.config_name = std::move(config_name);
  meta.state_count = trainer.table().states();
  meta.action_count = trainer.table().actions();
  if constexpr (detail::has_binner<std::decay_t<decltype(trainer.encoder())>>::value) {
    meta.bin_edges_rad = bin_edges_of(trainer.encoder().binner());
  }
  meta.actions.assign(trainer.actions().commands().begin(), trainer.actions().commands().end());
  meta.hyperparameters = std::move(hyperparameters);
  meta.training_episodes = trainer.training_episodes();
  meta.library_version = version_string;
  return meta;
}

/// Copies a loaded table into a table of the running type (fixed or dynamic sizes).
template <class Table>
void copy_table(const DynamicTable& from, Table& to) {
  if (from.states() != to.states() || from.actions() != to.actions()) {
    throw InvalidInput(
        fmt::format("invalid input copy_table: a {} x {} table does not fit a {} x {} "
                    "table",
                    from.states(), from.actions(), to.states(), to.actions()));
  }
  for (std::size_t s = 0; s < from.states(); ++s) {
    for (std::size_t a = 0; a < from.actions(); ++a) {
      to.set_value(s, a, from.value(s, a));
      to.set_visits(s, a, from.visits(s, a));
    }
  }
}

}  // namespace qrecover::io
