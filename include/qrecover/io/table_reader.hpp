// Reading a table file: parse_table checks every byte of a file held in memory, load_table
// reads one from disk. The format is described in docs/reliability.md.
#pragma once

#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/crc32.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_text.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace qrecover::io {

namespace detail {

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
    "library_version", "config",        "training_episodes", "states",
    "actions",         "bin_edges_rad", "trim_rad_s"};

inline bool is_scalar_key(std::string_view key) {
  for (const std::string_view k : scalar_keys) {
    if (k == key) {
      return true;
    }
  }
  return false;
}

/// A record line cut into its key's words and its value: `KEY [ARGUMENT]: VALUE`, blanks
/// (spaces and tabs) around each part not counting.
struct RecordText {
  std::string_view word;      ///< e.g. "q"
  std::string_view argument;  ///< e.g. "3"; empty when the key is one word
  std::string_view key;       ///< the whole key, for messages
  std::string_view value;
};

inline RecordText split_record(std::string_view text, std::size_t line,
                               const std::filesystem::path& file) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    fail(file, line, fmt::format("expected 'key: value', found '{}'", excerpt(text)));
  }
  RecordText r;
  r.key = trim_blanks(text.substr(0, colon));
  const std::string_view rest = text.substr(colon + 1);
  if (!rest.empty() && !is_blank(rest.front())) {
    fail(file, line, fmt::format("expected a blank after '{}:'", excerpt(r.key)));
  }
  r.value = trim_blanks(rest);
  const std::vector<std::string_view> words = split_blanks(r.key);
  if (words.empty() || words.size() > 2) {
    fail(file, line, fmt::format("unknown key '{}'", excerpt(r.key)));
  }
  r.word = words[0];
  r.argument = words.size() == 2 ? words[1] : std::string_view();
  return r;
}

/// A line that holds no record: empty, blanks only, or a comment ('#' after any blanks).
inline bool is_comment_or_blank(std::string_view line) {
  const std::string_view text = trim_blanks(line);
  return text.empty() || text.front() == '#';
}

/// The first records of every table file, in this order: everything else is sized from them.
inline constexpr std::string_view header_keys[] = {"library_version", "config", "training_episodes",
                                                   "states", "actions"};

/// Refuses a file whose `n`-th record (0-based) is not the header's `n`-th key.
inline void check_header_record(std::size_t n, const RecordText& r, std::size_t line,
                                const std::filesystem::path& file) {
  if (n < std::size(header_keys) && (r.word != header_keys[n] || !r.argument.empty())) {
    fail(file, line,
         fmt::format("expected '{}: ...', found '{}': a table file starts with library_version, "
                     "config, training_episodes, states and actions, in this order",
                     header_keys[n], excerpt(r.key)));
  }
}

inline void read_record(const RecordText& r, std::size_t line, const std::filesystem::path& file,
                        Records& records) {
  const std::string_view word = r.word;
  const std::string_view argument = r.argument;
  const std::string_view value = r.value;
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
      fail(file, line, fmt::format("unknown key '{}'", excerpt(r.key)));
    }
    insert_unique(records.scalars, word, r.key);
  } else if (word == "hyperparameter") {  // the name is checked with the meta
    insert_unique(records.hyperparameters, argument, r.key);
    records.hyperparameter_order.emplace_back(argument, LineRecord{line, value});
  } else if (word == "action") {
    insert_unique(records.actions, index_of("action"), r.key);
  } else if (word == "q") {
    insert_unique(records.q_rows, index_of("state"), r.key);
  } else if (word == "visits") {
    insert_unique(records.visit_rows, index_of("state"), r.key);
  } else {
    fail(file, line, fmt::format("unknown key '{}'", excerpt(r.key)));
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

/// The line of the record a meta problem comes from (0 when no one line is at fault).
inline std::size_t line_of(const MetaProblem& problem, const Records& records) {
  switch (problem.field) {
    case MetaField::config_name:
      return records.scalars.at("config").line;
    case MetaField::bin_edges:
      return records.scalars.at("bin_edges_rad").line;
    case MetaField::actions:
      return records.actions.at(problem.index).line;
    case MetaField::hyperparameters:
      return records.hyperparameter_order.at(problem.index).second.line;
    case MetaField::counts:
      break;
  }
  return 0;
}

/// Refuses a file larger than a table of its sizes can be (table_file_size_limit).
inline void check_file_size(std::uint64_t bytes, std::uint64_t states, std::uint64_t actions,
                            const std::filesystem::path& file) {
  if (bytes > table_file_size_limit(states, actions)) {
    fail(file, 0,
         fmt::format("the file is {} bytes, more than a table of {} states x {} actions may take "
                     "({} bytes, comments included)",
                     bytes, states, actions, table_file_size_limit(states, actions)));
  }
}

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

struct Lines {
  std::vector<std::string_view> lines;
  bool ends_with_newline = false;
};

/// 2. The lines; only printable ASCII and tabs belong in a table file.
inline Lines split_lines(std::string_view text, const std::filesystem::path& file) {
  Lines out;
  std::vector<std::string_view>& lines = out.lines;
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
  out.ends_with_newline = line_start == text.size();
  if (!out.ends_with_newline) {
    lines.push_back(text.substr(line_start));
  }

  return out;
}

/// 3. The checksum line comes last and covers every byte before it; returns its index.
inline std::size_t check_checksum(std::string_view text, const Lines& split,
                                  const std::filesystem::path& file) {
  const std::vector<std::string_view>& lines = split.lines;
  const bool ends_with_newline = split.ends_with_newline;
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

  return crc_index;
}

/// 4. The records between the first line and the checksum, each known key exactly once.
inline Records read_records(const std::vector<std::string_view>& lines, std::size_t crc_index,
                            const std::filesystem::path& file) {
  Records records;
  std::size_t n = 0;
  for (std::size_t i = 1; i < crc_index; ++i) {
    if (is_comment_or_blank(lines[i])) {
      continue;
    }
    const RecordText r = split_record(lines[i], i + 1, file);
    check_header_record(n++, r, i + 1, file);
    read_record(r, i + 1, file, records);
  }

  return records;
}

/// 5. What the table means, checked against the rules every meta keeps.
inline TableMeta read_meta(const Records& records, const std::filesystem::path& file) {
  TableMeta meta;
  {
    const auto& r = require_scalar(records, "library_version", file);
    if (r.value.empty() || !is_valid_text_value(r.value)) {
      fail(file, r.line, "library_version must be non-empty");
    }
    meta.library_version = std::string(r.value);
  }
  const auto& config_record = require_scalar(records, "config", file);
  meta.config_name = std::string(config_record.value);
  {
    const auto& r = require_scalar(records, "training_episodes", file);
    meta.training_episodes =
        static_cast<std::size_t>(parse_count(r.value, file, r.line, "training_episodes"));
  }
  if (const auto trim = records.scalars.find("trim_rad_s"); trim != records.scalars.end()) {
    meta.trim_rad_s = parse_finite(trim->second.value, file, trim->second.line, "trim_rad_s");
  }
  const auto& states_record = require_scalar(records, "states", file);
  const std::uint64_t states = parse_count(states_record.value, file, states_record.line, "states");
  const auto& actions_record = require_scalar(records, "actions", file);
  const std::uint64_t actions =
      parse_count(actions_record.value, file, actions_record.line, "actions");
  if (states == 0) {
    fail(file, states_record.line, "states must be >= 1");
  }
  if (actions == 0) {
    fail(file, actions_record.line, "actions must be >= 1");
  }
  // Every row must be present before anything is sized from these counts.
  require_rows(records.actions, actions, "action", "actions", file);
  require_rows(records.q_rows, states, "q", "states", file);
  require_rows(records.visit_rows, states, "visits", "states", file);
  meta.state_count = static_cast<std::size_t>(states);
  meta.action_count = static_cast<std::size_t>(actions);

  const auto& edges_record = require_scalar(records, "bin_edges_rad", file);
  for (const std::string_view token : split_blanks(edges_record.value)) {
    meta.bin_edges_rad.push_back(parse_finite(
        token, file, edges_record.line, fmt::format("bin edge {}", meta.bin_edges_rad.size())));
  }
  for (const auto& [name, record] : records.hyperparameter_order) {
    meta.hyperparameters.emplace_back(std::string(name), std::string(record.value));
  }
  for (const auto& [index, record] : records.actions) {
    const auto tokens = split_blanks(record.value);
    if (tokens.size() != 2) {
      fail(file, record.line,
           fmt::format("action {}: expected 2 numbers (linear m/s, angular rad/s), found {}", index,
                       tokens.size()));
    }
    meta.actions.push_back(VelocityCommand{
        parse_finite(tokens[0], file, record.line, fmt::format("action {} linear", index)),
        parse_finite(tokens[1], file, record.line, fmt::format("action {} angular", index))});
  }
  if (const std::optional<MetaProblem> problem =
          find_meta_problem(meta, meta.state_count, meta.action_count)) {
    fail(file, line_of(*problem, records), problem->cause);
  }

  return meta;
}

/// 6. The Q values and visit counts.
inline DynamicTable read_rows(const Records& records, const TableMeta& meta,
                              const std::filesystem::path& file) {
  // Rows: count the numbers on every line first, so a bad count never sizes an allocation.
  std::vector<std::vector<std::string_view>> q_tokens;
  std::vector<std::vector<std::string_view>> visit_tokens;
  q_tokens.reserve(records.q_rows.size());
  visit_tokens.reserve(records.visit_rows.size());
  auto collect = [&](const std::map<std::uint64_t, LineRecord>& rows, std::string_view key,
                     std::string_view what, std::vector<std::vector<std::string_view>>& out) {
    for (const auto& [index, record] : rows) {
      out.push_back(split_blanks(record.value));
      if (out.back().size() != meta.action_count) {
        fail(file, record.line,
             fmt::format("{} {}: expected {} {} (actions: {}), found {}", key, index,
                         meta.action_count, what, meta.action_count, out.back().size()));
      }
    }
  };
  collect(records.q_rows, "q", "values", q_tokens);
  collect(records.visit_rows, "visits", "counts", visit_tokens);

  DynamicTable table(meta.state_count, meta.action_count);
  for (std::size_t s = 0; s < meta.state_count; ++s) {
    const std::size_t q_line = records.q_rows.at(s).line;
    const std::size_t visits_line = records.visit_rows.at(s).line;
    for (std::size_t a = 0; a < meta.action_count; ++a) {
      table.set_value(s, a,
                      parse_finite(q_tokens[s][a], file, q_line, fmt::format("Q({}, {})", s, a)));
      table.set_visits(s, a,
                       parse_count(visit_tokens[s][a], file, visits_line,
                                   fmt::format("visit count ({}, {})", s, a)));
    }
  }
  return table;
}

}  // namespace detail

namespace detail {

/// The header's table sizes, read from the first bytes of a file (`prefix`, its complete lines
/// only) with the same rules as the whole file; nullopt when the prefix ends first.
struct HeaderSizes {
  std::uint64_t states = 0;
  std::uint64_t actions = 0;
};

inline std::optional<HeaderSizes> header_sizes(std::string_view prefix,
                                               const std::filesystem::path& file) {
  check_first_line(prefix, file);
  const std::size_t last_newline = prefix.rfind('\n');
  if (last_newline == std::string_view::npos) {
    return std::nullopt;
  }
  const Lines split = split_lines(prefix.substr(0, last_newline + 1), file);
  HeaderSizes sizes;
  std::size_t n = 0;
  for (std::size_t i = 1; i < split.lines.size(); ++i) {
    const std::string_view line = split.lines[i];
    if (is_comment_or_blank(line) || line.substr(0, 6) == "crc32:") {
      continue;  // a short file's checksum line: the whole-file check reports it
    }
    const RecordText r = split_record(line, i + 1, file);
    check_header_record(n, r, i + 1, file);
    if (n == 3) {
      sizes.states = parse_count(r.value, file, i + 1, "states");
    } else if (n == 4) {
      sizes.actions = parse_count(r.value, file, i + 1, "actions");
      return sizes;
    }
    ++n;
  }
  return std::nullopt;
}

}  // namespace detail

/// Parses and validates a whole table file held in memory; `file` only names it in errors.
inline LoadedTable parse_table(std::string_view text, const std::filesystem::path& file) {
  detail::check_first_line(text, file);
  const detail::Lines lines = detail::split_lines(text, file);
  const std::size_t crc_index = detail::check_checksum(text, lines, file);
  const detail::Records records = detail::read_records(lines.lines, crc_index, file);
  TableMeta meta = detail::read_meta(records, file);
  detail::check_file_size(text.size(), meta.state_count, meta.action_count, file);
  DynamicTable table = detail::read_rows(records, meta, file);
  return LoadedTable{std::move(meta), std::move(table)};
}

/// Reads and validates a table file. Throws TableFileError naming the file, the line and the
/// cause; the file is only read. Memory stays bounded by what the header's sizes allow: the
/// file must be a regular file (a FIFO or a device is refused before reading), and only its
/// first 64 KiB are read before its size is held against table_file_size_limit(states,
/// actions) (a file whose header cannot be read there is held against the smallest table's).
inline LoadedTable load_table(const std::filesystem::path& file) {
  std::string text;
  try {
    detail::OpenedFile opened = detail::open_regular_file(file, table_file_max_bytes);
    detail::read_at_most(opened.fd.get(), file, std::min(opened.size, table_file_header_bytes),
                         text, true);
    // A file whose header cannot be read here is held against the smallest table: read whole
    // only when it is that small, so that parse_table names its first fault (a damaged file
    // as damaged).
    std::optional<TableFileError> header_problem;
    detail::HeaderSizes bound{1, 1};
    try {
      if (const std::optional<detail::HeaderSizes> sizes = detail::header_sizes(text, file)) {
        if (const std::optional<std::string> problem =
                table_size_problem(sizes->states, sizes->actions)) {
          detail::fail(file, 0, *problem);
        }
        bound = *sizes;
      } else if (opened.size > text.size()) {
        detail::fail(file, 0,
                     fmt::format("no header (library_version, config, training_episodes, states, "
                                 "actions) in the first {} bytes",
                                 text.size()));
      }
    } catch (const TableFileError& e) {
      header_problem.emplace(e);
    }
    if (opened.size > table_file_size_limit(bound.states, bound.actions)) {
      if (header_problem) {
        throw *header_problem;
      }
      detail::check_file_size(opened.size, bound.states, bound.actions, file);
    }
    text.reserve(opened.size);
    detail::read_at_most(opened.fd.get(), file, opened.size, text, false);
  } catch (const TableFileError&) {
    throw;
  } catch (const FileError& e) {
    throw TableFileError(e.file(), e.line(), e.cause());
  }
  return parse_table(text, file);
}

}  // namespace qrecover::io
