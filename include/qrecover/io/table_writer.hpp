// Writing a table file: its text (format_table) and the atomic save (save_table). The format is
// described in docs/reliability.md. Doubles are written in their shortest round-trip form, so
// save -> load is bit-exact.
#pragma once

#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/crc32.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>

namespace qrecover::io {

/// The file's text for `table` and `meta` (what save_table writes). Throws TableFileError,
/// naming `file` in the message, if the meta does not describe the table or a value is not
/// finite: a file that would not load is never written.
template <class Table>
std::string format_table(const TableMeta& meta, const Table& table,
                         const std::filesystem::path& file = "(table text)") {
  const std::size_t states = table.states();
  const std::size_t actions = table.actions();
  if (const std::optional<MetaProblem> problem = find_meta_problem(meta, states, actions)) {
    detail::fail(file, 0, fmt::format("refusing to save: {}; nothing was written", problem->cause));
  }

  // Literal format strings at every call: fmt checks them at compile time (C++20 requires it).
  fmt::memory_buffer buffer;
  const auto out = std::back_inserter(buffer);
  fmt::format_to(out, "{} {}\n", table_file_magic, table_file_format_version);
  fmt::format_to(out,
                 "# A qrecover Q table. Any edit needs a new last line (CRC-32 of every byte "
                 "before it):\n# see docs/reliability.md, \"Recovering a table by hand\".\n");
  fmt::format_to(out, "library_version: {}\n", version_string);
  fmt::format_to(out, "config: {}\n", meta.config_name);
  fmt::format_to(out, "training_episodes: {}\n",
                 std::min<std::uint64_t>(meta.training_episodes, table_file_max_count));
  fmt::format_to(out, "states: {}\n", states);
  fmt::format_to(out, "actions: {}\n", actions);
  if (meta.trim_rad_s != 0.0) {  // tables without a trim keep the older form
    fmt::format_to(out, "trim_rad_s: {}\n", meta.trim_rad_s);
  }
  if (const std::optional<MeasuredDamage>& d = meta.lane_damage) {
    fmt::format_to(out,
                   "# the lane's turn-rate damage, rad/s: the damage, the turn rate it was "
                   "measured at, its spread\nlane_damage_rad_s: {} {} {}\n",
                   d->rate_rad_s, d->turn_rad_s, d->spread_rad_s);
  }
  for (const auto& [name, value] : meta.hyperparameters) {
    fmt::format_to(out, "hyperparameter {}: {}\n", name, value);
  }
  fmt::format_to(out,
                 "# combined-angle bin edges, rad: angle bin = number of edges <= angle\n"
                 "bin_edges_rad:");
  for (const double edge : meta.bin_edges_rad) {
    fmt::format_to(out, " {}", edge);
  }
  fmt::format_to(out, "\n# action A: linear m/s, angular rad/s\n");
  for (std::size_t a = 0; a < actions; ++a) {
    fmt::format_to(out, "action {}: {} {}\n", a, meta.actions[a].linear, meta.actions[a].angular);
  }
  fmt::format_to(out, "# q S: Q(S, A) for A = 0 .. {}\n", actions - 1);
  for (std::size_t s = 0; s < states; ++s) {
    fmt::format_to(out, "q {}:", s);
    for (std::size_t a = 0; a < actions; ++a) {
      const double v = table.value(s, a);
      if (!std::isfinite(v)) {
        detail::fail(file, 0,
                     fmt::format("refusing to save: Q({}, {}) = {} is not finite; nothing was "
                                 "written",
                                 s, a, v));
      }
      fmt::format_to(out, " {}", v);
    }
    fmt::format_to(out, "\n");
  }
  fmt::format_to(out, "# visits S: updates of (S, A) for A = 0 .. {}\n", actions - 1);
  for (std::size_t s = 0; s < states; ++s) {
    fmt::format_to(out, "visits {}:", s);
    for (std::size_t a = 0; a < actions; ++a) {
      // Saturates at the loader's limit (no training gets there).
      const std::uint64_t n = std::min<std::uint64_t>(table.visits(s, a), table_file_max_count);
      fmt::format_to(out, " {}", n);
    }
    fmt::format_to(out, "\n");
  }
  const std::uint32_t crc = crc32(std::string_view(buffer.data(), buffer.size()));
  fmt::format_to(out, "crc32: {:08x}\n", crc);
  return fmt::to_string(buffer);
}

namespace detail {
/// Runs `save`; its FileError becomes the TableFileError a table's save throws.
template <class Save>
void as_table_save(Save&& save) {
  try {
    save();
  } catch (const FileError& e) {
    throw TableFileError(e.file(), e.line(), e.cause());
  }
}
}  // namespace detail

/// Saves atomically: after a crash at any instant `file` holds the old table or the new one.
/// Throws TableFileError (with the system's reason, e.g. "No space left on device"); then
/// `file` is exactly as it was.
template <class Table>
void save_table(SaveTarget& target, const TableMeta& meta, const Table& table) {
  const std::string text = format_table(meta, table, target.file());
  detail::as_table_save([&] { target.replace(text); });
}

/// The same into the file `file` names now.
template <class Table>
void save_table(const std::filesystem::path& file, const TableMeta& meta, const Table& table) {
  const std::string text = format_table(meta, table, file);
  detail::as_table_save([&] { SaveTarget(file).replace(text); });
}

}  // namespace qrecover::io
