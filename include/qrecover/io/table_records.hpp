// The records of a table file's body (`KEY [ARGUMENT]: VALUE`), by key, with their line numbers
// for messages: each known key exactly once, the header's keys first and in order. Step 4 of
// parse_table (table_reader.hpp).
#pragma once

#include "qrecover/io/table_lines.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_text.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qrecover::io::detail {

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
  /// The header's sizes (each at least 1), read as they are met: a row beyond them is refused
  /// on its own line, so that the rows kept never outnumber the table's.
  std::uint64_t state_count = 0;
  std::uint64_t action_count = 0;
};

inline constexpr std::string_view scalar_keys[] = {
    "library_version", "config",        "training_episodes", "states",
    "actions",         "bin_edges_rad", "trim_rad_s",        "lane_damage_rad_s"};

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

/// Refuses row `index` of an indexed group that must hold the indices 0 .. count-1.
inline void require_row_index(std::uint64_t index, std::uint64_t count, std::string_view key,
                              std::string_view count_key, std::size_t line,
                              const std::filesystem::path& file) {
  if (index >= count) {
    fail(file, line,
         fmt::format("'{} {}' is out of range: the file declares {}: {}", key, index, count_key,
                     count));
  }
}

/// A size of the header (states, actions): a count of at least 1.
inline std::uint64_t parse_size(const RecordText& r, std::size_t line,
                                const std::filesystem::path& file) {
  const std::uint64_t n = parse_count(r.value, file, line, r.word);
  if (n == 0) {
    fail(file, line, fmt::format("{} must be >= 1", r.word));
  }
  return n;
}

/// One record into `records`; the header's records (check_header_record) come before any row.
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
    if (word == "states" || word == "actions") {
      (word == "states" ? records.state_count : records.action_count) = parse_size(r, line, file);
    }
  } else if (word == "hyperparameter") {  // the name is checked with the meta
    insert_unique(records.hyperparameters, argument, r.key);
    records.hyperparameter_order.emplace_back(argument, LineRecord{line, value});
  } else if (word == "action") {
    const std::uint64_t index = index_of("action");
    require_row_index(index, records.action_count, word, "actions", line, file);
    insert_unique(records.actions, index, r.key);
  } else if (word == "q" || word == "visits") {
    const std::uint64_t index = index_of("state");
    require_row_index(index, records.state_count, word, "states", line, file);
    insert_unique(word == "q" ? records.q_rows : records.visit_rows, index, r.key);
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
    require_row_index(index, count, key, count_key, record.line, file);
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

/// Calls `on(record, line)` for each record of `text` before line `end_line` (the first line,
/// comments and blank lines passed over), the header's records checked to come first and in
/// order (check_header_record), until `on` returns false.
template <class On>
void for_each_record(std::string_view text, std::size_t end_line, const std::filesystem::path& file,
                     On&& on) {
  std::size_t n = 0;
  std::string_view line;
  for (LineCursor cursor(text); cursor.next(line) && cursor.number() < end_line;) {
    if (cursor.number() == 1 || is_comment_or_blank(line)) {
      continue;
    }
    const RecordText r = split_record(line, cursor.number(), file);
    check_header_record(n++, r, cursor.number(), file);
    if (!on(r, cursor.number())) {
      return;
    }
  }
}

/// 4. The records between the first line and the checksum (line `crc_line`), each known key
/// exactly once.
inline Records read_records(std::string_view text, std::size_t crc_line,
                            const std::filesystem::path& file) {
  Records records;
  for_each_record(text, crc_line, file, [&](const RecordText& r, std::size_t line) {
    read_record(r, line, file, records);
    return true;
  });
  return records;
}

}  // namespace qrecover::io::detail
