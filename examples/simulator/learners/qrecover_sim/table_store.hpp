// A learner's table on disk (qrecover-sim --qtable and inspect, the ROS node), through
// qrecover/io/table_file.hpp: validated load, atomic save.
#pragma once

#include "qrecover/config/learner_config.hpp"

#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/table_file.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace qrecover::sim {

/// What the table means under `config`, for the file header and the compatibility check.
inline io::TableMeta table_meta(const LearnerConfig& c, std::size_t training_episodes) {
  io::TableMeta m;
  m.config_name = c.name;
  for (const double d : c.bin_edges_deg) {
    m.bin_edges_rad.push_back(deg_to_rad(d));
  }
  m.state_count = c.state_count();
  m.action_count = c.action_count();
  for (const double w : c.actions_deg_s) {
    m.actions.push_back(VelocityCommand{c.speed_m_s, deg_to_rad(w)});
  }
  m.hyperparameters = {{"explorer", to_string(c.explorer)},
                       {"rate", to_string(c.rate)},
                       {"gamma", fmt::format("{}", c.gamma)},
                       {"lookahead_m", fmt::format("{}", c.lookahead_m)},
                       {"reward", to_string(c.reward)},
                       {"recovery_steps", c.recovery_enabled ? fmt::format("{}", c.recovery_steps)
                                                             : std::string("off")}};
  m.training_episodes = training_episodes;
  return m;
}

/// Whether `file` exists; an error while looking (e.g. permission denied) is thrown, not taken
/// for "absent", so a table that cannot be read is never silently replaced by a fresh one.
inline bool table_file_exists(const std::filesystem::path& file) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(file, ec);
  if (ec) {
    throw io::FileError(
        file, 0, fmt::format("cannot check whether the table file exists: {}", ec.message()));
  }
  return exists;
}

/// For --force-new: copies an existing `file` to FILE.bak (or FILE.bak.N when taken) and returns
/// the backup's name; nullopt when there is no file. The next save then replaces `file`.
inline std::optional<std::filesystem::path> backup_existing_table(
    const std::filesystem::path& file) {
  if (!table_file_exists(file)) {
    return std::nullopt;
  }
  return io::backup_file(file);
}

/// Loads `file` into the trainer when it exists; returns false when there is no file.
/// Throws io::TableFileError (naming the file, line and cause) when the file is invalid or
/// was learnt under another configuration; the file is never modified.
template <class TrainerT>
bool load_table_into(const std::filesystem::path& file, const LearnerConfig& config,
                     TrainerT& trainer) {
  if (!table_file_exists(file)) {
    return false;
  }
  const io::LoadedTable loaded = io::load_table(file);
  io::require_compatible(loaded.meta, table_meta(config, trainer.training_episodes()), file);
  io::copy_table(loaded.table, trainer.table());
  trainer.set_training_episodes(loaded.meta.training_episodes);
  return true;
}

template <class TrainerT>
void save_table_from(const std::filesystem::path& file, const LearnerConfig& config,
                     const TrainerT& trainer) {
  io::save_table(file, table_meta(config, trainer.training_episodes()), trainer.table());
}

}  // namespace qrecover::sim
