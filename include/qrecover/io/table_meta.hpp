// What a table file holds (TableMeta, LoadedTable) and the one set of rules a meta must keep
// to describe a table. The saver checks them before writing, the loader after reading, so a
// file that one accepts the other accepts too.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/dimension.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/robot/lane_estimates.hpp"
#include "qrecover/table/q_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qrecover::io {

/// A table file is missing, unreadable, malformed, corrupted or does not fit the running
/// configuration. what() names the file, the line (when one is at fault) and the cause.
class TableFileError : public FileError {
public:
  using FileError::FileError;
};

inline constexpr int table_file_format_version = 1;
/// Longer lines are refused before anything is parsed.
inline constexpr std::size_t table_file_max_line_bytes = std::size_t{1} << 20;
inline constexpr std::size_t table_file_max_bytes = std::size_t{1} << 30;

// What a table may hold, so that every file the saver writes keeps to the loader's limits
// whatever the values: the longest number the saver writes is 24 characters (a double in its
// shortest round-trip form, e.g. -2.2250738585072014e-308; a count is at most 16 digits), so a
// row of 40000 numbers fits in a line.
inline constexpr std::size_t table_file_max_number_chars = 24;
inline constexpr std::size_t table_file_max_actions = 40000;
inline constexpr std::size_t table_file_max_bin_edges = 40000;
/// Config name, library version, hyperparameter names and values.
inline constexpr std::size_t table_file_max_text_chars = 256;
inline constexpr std::size_t table_file_max_hyperparameters = 64;
/// Training episodes and visit counts in a file: at most 2^53, the largest integer every double
/// holds exactly, and far beyond any training (2^53 steps at 100 Hz take 2.8 million years). The
/// loader refuses more (it was edited in), so a counter read from a file never wraps when
/// training goes on; the saver writes a larger one as 2^53 (saturates).
inline constexpr std::uint64_t table_file_max_count = std::uint64_t{1} << 53;
/// The first 5 records (library_version, config, training_episodes, states, actions) must end
/// within this many bytes: the loader sizes everything else from them.
inline constexpr std::size_t table_file_header_bytes = std::size_t{64} << 10;

/// The largest file a table of `states` x `actions` may be: 2 MiB (header, bin edges,
/// hyperparameters, comments) + 80 bytes per action + 60 per state + 46 per entry (a value and
/// a count with their blanks). The saver writes less; the rest is room for comments. Saturates
/// instead of wrapping.
inline std::uint64_t table_file_size_limit(std::uint64_t states, std::uint64_t actions) noexcept {
  constexpr std::uint64_t max = ~std::uint64_t{0};
  const auto mul = [](std::uint64_t a, std::uint64_t b) {
    return a != 0 && b > max / a ? max : a * b;
  };
  const auto add = [](std::uint64_t a, std::uint64_t b) { return b > max - a ? max : a + b; };
  return add(add(add(std::uint64_t{2} << 20, mul(80, actions)), mul(60, states)),
             mul(46, mul(states, actions)));
}

/// Why a table of `states` x `actions` cannot be kept in a file, or nothing: too many actions
/// for a row to fit in a line, or a file that could pass table_file_max_bytes.
inline std::optional<std::string> table_size_problem(std::uint64_t states, std::uint64_t actions) {
  if (actions > table_file_max_actions) {
    return fmt::format(
        "{} actions are more than a table file holds ({}: a row must fit in a "
        "{}-byte line)",
        actions, table_file_max_actions, table_file_max_line_bytes);
  }
  if (table_file_size_limit(states, actions) > table_file_max_bytes) {
    return fmt::format(
        "{} states x {} actions are more than a table file holds (its file could "
        "reach {} bytes, the limit is {})",
        states, actions, table_file_size_limit(states, actions), table_file_max_bytes);
  }
  return std::nullopt;
}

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
  /// The learned trim (rad/s, CommandTrim) the table was learnt with; written only when not 0.
  double trim_rad_s = 0.0;
  /// The turn-rate damage the lane measured (LaneShield::recall); written only when there is one.
  std::optional<MeasuredDamage> lane_damage;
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

inline bool is_valid_name(std::string_view name) {
  if (name.empty() || name.size() > table_file_max_text_chars) {
    return false;
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) {
      return false;
    }
  }
  return true;
}

/// A value that survives the round trip through one line: printable ASCII, no surrounding
/// blanks (they would be indistinguishable from the separator), at most 256 characters.
inline bool is_valid_text_value(std::string_view value) {
  if (value.size() > table_file_max_text_chars) {
    return false;
  }
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      return false;
    }
  }
  return value.empty() || (value.front() != ' ' && value.back() != ' ');
}

}  // namespace detail

/// The part of a TableMeta that broke a rule; the loader turns it into a line of the file.
enum class MetaField { config_name, counts, actions, bin_edges, hyperparameters, lane_damage };

struct MetaProblem {
  MetaField field;
  std::size_t index;  ///< which action, edge or hyperparameter (0 for the others)
  std::string cause;
};

/// The first rule `meta` breaks as the description of a `states` x `actions` table, or
/// nothing. Checked by the saver before writing and by the loader after reading.
inline std::optional<MetaProblem> find_meta_problem(const TableMeta& meta, std::size_t states,
                                                    std::size_t actions) {
  if (meta.config_name.empty() || !detail::is_valid_text_value(meta.config_name)) {
    return MetaProblem{MetaField::config_name, 0,
                       fmt::format("config name '{}' must be non-empty printable ASCII without "
                                   "surrounding blanks, at most {} characters",
                                   detail::excerpt(meta.config_name), table_file_max_text_chars)};
  }
  if (std::optional<std::string> cause = table_size_problem(states, actions)) {
    return MetaProblem{MetaField::counts, 0, std::move(*cause)};
  }
  if (meta.state_count != 0 && meta.state_count != states) {
    return MetaProblem{
        MetaField::counts, 0,
        fmt::format("the meta says {} states, the table has {}", meta.state_count, states)};
  }
  if (meta.action_count != 0 && meta.action_count != actions) {
    return MetaProblem{
        MetaField::counts, 0,
        fmt::format("the meta says {} actions, the table has {}", meta.action_count, actions)};
  }
  if (meta.actions.size() != actions) {
    return MetaProblem{
        MetaField::counts, 0,
        fmt::format("the meta lists {} actions, the table has {}", meta.actions.size(), actions)};
  }
  for (std::size_t i = 0; i < meta.actions.size(); ++i) {
    const VelocityCommand& c = meta.actions[i];
    if (!std::isfinite(c.linear) || !std::isfinite(c.angular)) {
      return MetaProblem{MetaField::actions, i,
                         fmt::format("action {} = ({}, {}) is not finite", i, c.linear, c.angular)};
    }
  }
  const std::vector<double>& edges = meta.bin_edges_rad;
  if (edges.size() > table_file_max_bin_edges) {
    return MetaProblem{MetaField::bin_edges, 0,
                       fmt::format("{} bin edges are more than a table file holds ({})",
                                   edges.size(), table_file_max_bin_edges)};
  }
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (!std::isfinite(edges[i])) {
      return MetaProblem{MetaField::bin_edges, i,
                         fmt::format("bin edge {} = {} is not finite", i, edges[i])};
    }
    if (i > 0 && !(edges[i] > edges[i - 1])) {
      return MetaProblem{
          MetaField::bin_edges, i,
          fmt::format("bin edge {} = {} is not greater than edge {} = {}: edges must be strictly "
                      "increasing",
                      i, edges[i], i - 1, edges[i - 1])};
    }
  }
  if (!edges.empty() && states % (edges.size() + 1) != 0) {
    return MetaProblem{MetaField::bin_edges, 0,
                       fmt::format("{} bin edges make {} angle bins, but {} states are not a "
                                   "multiple of it",
                                   edges.size(), edges.size() + 1, states)};
  }
  if (const std::optional<MeasuredDamage>& d = meta.lane_damage) {
    if (!std::isfinite(d->rate_rad_s) || !std::isfinite(d->turn_rad_s) ||
        !std::isfinite(d->spread_rad_s) || d->spread_rad_s < 0.0) {
      return MetaProblem{MetaField::lane_damage, 0,
                         fmt::format("lane_damage_rad_s {} {} {} must be finite, its spread (the "
                                     "third) >= 0",
                                     d->rate_rad_s, d->turn_rad_s, d->spread_rad_s)};
    }
  }
  for (std::size_t i = 0; i < meta.hyperparameters.size(); ++i) {
    const auto& [name, value] = meta.hyperparameters[i];
    if (i == table_file_max_hyperparameters) {
      return MetaProblem{
          MetaField::hyperparameters, i,
          fmt::format("more than {} hyperparameters", table_file_max_hyperparameters)};
    }
    if (!detail::is_valid_name(name)) {
      return MetaProblem{MetaField::hyperparameters, i,
                         fmt::format("hyperparameter name '{}' must be non-empty, at most {} "
                                     "characters, and use only A-Z a-z 0-9 _ . -",
                                     detail::excerpt(name), table_file_max_text_chars)};
    }
    if (!detail::is_valid_text_value(value)) {
      return MetaProblem{MetaField::hyperparameters, i,
                         fmt::format("hyperparameter {} = '{}' must be printable ASCII without "
                                     "surrounding blanks, at most {} characters",
                                     name, detail::excerpt(value), table_file_max_text_chars)};
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (meta.hyperparameters[j].first == name) {
        return MetaProblem{MetaField::hyperparameters, i,
                           fmt::format("hyperparameter '{}' is given twice", name)};
      }
    }
  }
  return std::nullopt;
}

}  // namespace qrecover::io
