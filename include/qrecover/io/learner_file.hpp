// A trained learner on disk in one call each way: save_learner writes the table with everything
// that defines the learner (LearnerConfig) and its training-episode count; load_learner refuses
// a file whose table means something else, naming the difference, and restores the rest.
//
//   qrecover::io::save_learner("magni.qtable", config, trainer);
//   if (auto restored = qrecover::io::load_learner("magni.qtable", config, trainer)) {
//     for (const auto& note : restored->notes) { ... }  // e.g. another gamma than the file's
//   }
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/table_compat.hpp"
#include "qrecover/io/table_copy.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_reader.hpp"
#include "qrecover/io/table_writer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace qrecover::io {

namespace detail {
/// A field's value as a record: numbers in the shortest form that reads back, kinds by name,
/// flags on or off.
template <class T>
std::string record_text(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "on" : "off";
  } else if constexpr (std::is_enum_v<T>) {
    return to_string(v);
  } else if constexpr (std::is_arithmetic_v<T>) {
    return fmt::format("{}", v);
  } else {  // a list (none is a record today)
    std::string out;
    for (const double x : v) {
      out += fmt::format("{}{}", out.empty() ? "" : ",", x);
    }
    return out;
  }
}
}  // namespace detail

/// The file header of a table learnt under `c`: its meaning (name, edges, actions) and every
/// hyperparameter, in the units of LearnerConfig.
inline TableMeta learner_meta(const LearnerConfig& c, std::size_t training_episodes) {
  TableMeta m;
  m.config_name = c.name;
  for (const double d : c.bin_edges_deg) {
    m.bin_edges_rad.push_back(deg_to_rad(d));
  }
  m.state_count = c.state_count();
  m.action_count = c.action_count();
  for (const double w : c.actions_deg_s) {
    m.actions.push_back(VelocityCommand{c.speed_m_s, deg_to_rad(w)});
  }
  // Every other field is a record while active (for_each_learner_field's order is the records').
  for_each_learner_field([&](const auto& f) {
    if (f.name.record == nullptr) {
      return;  // the edges, actions and speed above; recovery_enabled as recovery_steps "off"
    }
    if (f.active(c)) {
      m.hyperparameters.emplace_back(f.name.record, detail::record_text(f.of(c)));
    } else if (f.off_when_inactive) {
      m.hyperparameters.emplace_back(f.name.record, "off");
    }
  });
  m.training_episodes = training_episodes;
  return m;
}

namespace detail {
/// Refuses a config that does not describe the trainer it is saved or restored with (the
/// file would then claim a meaning the table does not have).
template <class TrainerT>
void require_describes(const LearnerConfig& c, const TrainerT& trainer,
                       const std::filesystem::path& file) {
  std::vector<std::string> problems;
  if (trainer.actions().size() != c.action_count() || trainer.table().states() != c.state_count()) {
    problems.push_back(fmt::format("the config has {} states x {} actions, the trainer {} x {}",
                                   c.state_count(), c.action_count(), trainer.table().states(),
                                   trainer.actions().size()));
  } else {
    for (std::size_t a = 0; a < c.action_count(); ++a) {
      const VelocityCommand expected{c.speed_m_s, deg_to_rad(c.actions_deg_s[a])};
      if (trainer.actions()[a] != expected) {
        problems.push_back(fmt::format("action {} is {} in the config, {} in the trainer", a,
                                       show_action(expected), show_action(trainer.actions()[a])));
        break;
      }
    }
  }
  if (trainer.params().learning.gamma != c.learning.gamma) {
    problems.push_back(fmt::format("gamma is {} in the config, {} in the trainer", c.learning.gamma,
                                   trainer.params().learning.gamma));
  }
  if (trainer.params().angle.lookahead_m != c.angle.lookahead_m) {
    problems.push_back(fmt::format("lookahead_m is {} in the config, {} in the trainer",
                                   c.angle.lookahead_m, trainer.params().angle.lookahead_m));
  }
  if (!problems.empty()) {
    std::string cause = fmt::format("config '{}' does not describe this trainer: ", c.name);
    for (std::size_t i = 0; i < problems.size(); ++i) {
      cause += (i == 0 ? "" : "; ") + problems[i];
    }
    fail(file, 0, std::move(cause));
  }
}
}  // namespace detail

/// Why a table learnt under `config` could not be saved to a table file (too many actions or
/// states, a name or setting the format cannot hold), or nothing. Check it before training, so
/// that hours of training never end in a table that cannot be saved or loaded: the saver and
/// the loader keep to the same rule (find_meta_problem).
inline std::optional<std::string> learner_file_problem(const LearnerConfig& config) {
  const TableMeta meta = learner_meta(config, 0);
  if (const std::optional<MetaProblem> problem =
          find_meta_problem(meta, meta.state_count, meta.action_count)) {
    return fmt::format("config '{}' makes a table no table file can hold: {}",
                       detail::excerpt(config.name), problem->cause);
  }
  return std::nullopt;
}

/// Whether `file` exists; an error while looking (e.g. permission denied) is thrown, never taken
/// for "absent", so a table that cannot be read is never silently replaced by a fresh one.
inline bool table_file_exists(const std::filesystem::path& file) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(file, ec);
  if (ec) {
    throw FileError(file, 0,
                    fmt::format("cannot check whether the table file exists: {}", ec.message()));
  }
  return exists;
}

/// For starting fresh over a saved table: copies an existing `file` to FILE.bak (or FILE.bak.N
/// when taken) and returns the backup's name; nullopt when there is no file.
inline std::optional<std::filesystem::path> backup_existing_table(
    const std::filesystem::path& file) {
  if (!table_file_exists(file)) {
    return std::nullopt;
  }
  return backup_file(file);
}

/// Saves the trainer's table atomically, with `config`, the training-episode count and the
/// learned trim.
template <class TrainerT>
void save_learner(const std::filesystem::path& file, const LearnerConfig& config,
                  const TrainerT& trainer) {
  detail::require_describes(config, trainer, file);
  TableMeta meta = learner_meta(config, trainer.training_episodes());
  meta.trim_rad_s = trainer.trim().rate_rad_s();
  save_table(file, meta, trainer.table());
}

/// What load_learner restored, and the hyperparameters that differ from the file's (worth a
/// warning: they do not change what the table means).
struct RestoredLearner {
  std::size_t training_episodes = 0;
  std::vector<std::string> notes;
};

/// Restores table, training-episode count and trim from `file` into `trainer` (built from
/// `config`); nullopt, and the trainer untouched, when there is no file. Throws TableFileError
/// naming the file and every difference when the file is invalid or its table means something else;
/// the file is never modified.
template <class TrainerT>
std::optional<RestoredLearner> load_learner(const std::filesystem::path& file,
                                            const LearnerConfig& config, TrainerT& trainer) {
  if (!table_file_exists(file)) {
    return std::nullopt;
  }
  detail::require_describes(config, trainer, file);
  const LoadedTable loaded = load_table(file);
  const TableMeta running = learner_meta(config, trainer.training_episodes());
  require_compatible(loaded.meta, running, file);
  copy_table(loaded.table, trainer.table());
  trainer.set_training_episodes(loaded.meta.training_episodes);
  trainer.trim().set_rate_rad_s(loaded.meta.trim_rad_s);
  return RestoredLearner{loaded.meta.training_episodes, compatibility_notes(loaded.meta, running)};
}

}  // namespace qrecover::io
