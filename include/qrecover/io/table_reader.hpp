// Reading a table file: parse_table checks every byte of a file held in memory, load_table
// reads one from disk. The format is described in docs/reliability.md.
// The frame is checked in table_lines.hpp, the records are read in table_records.hpp; here, what
// they mean (the meta, the rows) and the bounded read from disk.
#pragma once

#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/table_bounds.hpp"
#include "qrecover/io/table_lines.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_records.hpp"
#include "qrecover/io/table_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qrecover::io {

namespace detail {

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
    case MetaField::lane_damage:
      return records.scalars.at("lane_damage_rad_s").line;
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
  if (const auto lane = records.scalars.find("lane_damage_rad_s"); lane != records.scalars.end()) {
    const LineRecord& r = lane->second;
    const auto tokens = split_blanks(r.value);
    if (tokens.size() != 3) {
      fail(file, r.line,
           fmt::format("lane_damage_rad_s needs 3 numbers (the damage, the turn rate it was "
                       "measured at, its spread), not {}",
                       tokens.size()));
    }
    meta.lane_damage =
        MeasuredDamage{parse_finite(tokens[0], file, r.line, "lane_damage_rad_s damage"),
                       parse_finite(tokens[1], file, r.line, "lane_damage_rad_s turn rate"),
                       parse_finite(tokens[2], file, r.line, "lane_damage_rad_s spread")};
  }
  (void)require_scalar(records, "states", file);  // read, at least 1, with the records
  (void)require_scalar(records, "actions", file);
  const std::uint64_t states = records.state_count;
  const std::uint64_t actions = records.action_count;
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
  check_stored_bounds(meta, records, file);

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
/// only) by the whole file's own rules and readers (for_each_record, read_record); nullopt when
/// the prefix, or its records before a checksum line, end first.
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
  const std::string_view lines = prefix.substr(0, last_newline + 1);
  check_lines(lines, file);
  // A short file's checksum line ends its records: the whole-file check reports the rest.
  const std::size_t crc_line = find_checksum_line(lines).number;
  Records header;
  std::size_t n = 0;
  for_each_record(lines, crc_line == 0 ? std::string_view::npos : crc_line, file,
                  [&](const RecordText& r, std::size_t line) {
                    read_record(r, line, file, header);
                    return ++n < std::size(header_keys);
                  });
  if (n < std::size(header_keys)) {
    return std::nullopt;
  }
  return HeaderSizes{header.state_count, header.action_count};
}

}  // namespace detail

/// Parses and validates a whole table file held in memory; `file` only names it in errors.
inline LoadedTable parse_table(std::string_view text, const std::filesystem::path& file) {
  detail::check_first_line(text, file);
  const std::size_t crc_line = detail::check_checksum(text, detail::check_lines(text, file), file);
  const detail::Records records = detail::read_records(text, crc_line, file);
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
