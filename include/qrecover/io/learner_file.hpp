// A trained learner on disk in one call each way: save_learner writes the table with everything
// that defines the learner (LearnerConfig) and its training-episode count; load_learner refuses
// a file whose table means something else, naming the difference, and restores the rest.
//
//   qrecover::io::save_learner("magni.qtable", config, trainer);
//   if (auto restored = qrecover::io::load_learner("magni.qtable", config, trainer)) {
//     for (const auto& note : restored->notes) { ... }  // e.g. another gamma than the file's
//   }
//
// From the file alone (its config, table, trim and limits), as the trainer type a program names:
//   auto learner = qrecover::io::load_learner<qrecover::presets::BestTrainer>("magni.qtable");
//   learner.trainer.begin_acting();  // then learner.trainer.act(pose, path) every period
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/make_trainer.hpp"
#include "qrecover/enum_names.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/table_compat.hpp"
#include "qrecover/io/table_copy.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_reader.hpp"
#include "qrecover/io/table_text.hpp"
#include "qrecover/io/table_writer.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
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

namespace detail {
/// What a save of `trainer` writes above its table, once the config is checked to describe it.
template <class TrainerT>
TableMeta saved_meta(const LearnerConfig& config, const TrainerT& trainer,
                     const std::filesystem::path& file) {
  require_describes(config, trainer, file);
  TableMeta meta = learner_meta(config, trainer.training_episodes());
  meta.trim_rad_s = trainer.trim().rate_rad_s();
  if (trainer.lane().enabled()) {
    meta.lane_damage = trainer.lane().damage().measured();
  }
  return meta;
}

/// What a trainer learnt besides its table, from the file's `meta`: the training-episode count,
/// the trim, and the lane's damage (recalled as a young estimate: at another speed it differs by
/// the damage's share of the speed, which the estimate's first samples take in).
template <class TrainerT>
void restore_learned(const TableMeta& meta, TrainerT& trainer) {
  trainer.set_training_episodes(meta.training_episodes);
  trainer.trim().set_rate_rad_s(meta.trim_rad_s);
  if (meta.lane_damage) {
    trainer.lane().recall(*meta.lane_damage);
  }
}
}  // namespace detail

/// Saves the trainer's table atomically, with `config`, the training-episode count, the
/// learned trim and the damage its lane measured.
template <class TrainerT>
void save_learner(const std::filesystem::path& file, const LearnerConfig& config,
                  const TrainerT& trainer) {
  save_table(file, detail::saved_meta(config, trainer, file), trainer.table());
}

/// The same through `target` (LearnerStore's: the file locked and loaded, never a swapped one).
template <class TrainerT>
void save_learner(SaveTarget& target, const LearnerConfig& config, const TrainerT& trainer) {
  save_table(target, detail::saved_meta(config, trainer, target.file()), trainer.table());
}

/// What load_learner restored, and the hyperparameters that differ from the file's (worth a
/// warning: they do not change what the table means).
struct RestoredLearner {
  std::size_t training_episodes = 0;
  std::vector<std::string> notes;
};

/// Restores table, training-episode count, trim and the lane's damage from `file` into `trainer`
/// (built from `config`); nullopt, and the trainer untouched, when there is no file. Throws
/// TableFileError naming the file and every difference when the file is invalid or its table means
/// something else; the file is never modified. With OtherSpeed::use a table learnt at another speed
/// is restored too, noted among the notes.
template <class TrainerT>
std::optional<RestoredLearner> load_learner(const std::filesystem::path& file,
                                            const LearnerConfig& config, TrainerT& trainer,
                                            OtherSpeed other_speed = OtherSpeed::refuse) {
  if (!table_file_exists(file)) {
    return std::nullopt;
  }
  detail::require_describes(config, trainer, file);
  const LoadedTable loaded = load_table(file);
  const TableMeta running = learner_meta(config, trainer.training_episodes());
  require_compatible(loaded.meta, running, file, other_speed);
  copy_table(loaded.table, trainer.table());
  detail::restore_learned(loaded.meta, trainer);
  RestoredLearner restored{loaded.meta.training_episodes,
                           compatibility_notes(loaded.meta, running)};
  if (const std::optional<SpeedChange> speed = speed_change(loaded.meta, running)) {
    restored.notes.push_back(fmt::format(
        "the table was learnt at {} m/s and is used at {} m/s (its turn rates, its trim, the "
        "lane's damage)",
        speed->in_file_m_s, speed->running_m_s));
  }
  return restored;
}

namespace detail {
/// A record's text as the field's value: the reverse of record_text.
template <class T>
T record_value(std::string_view text, const std::filesystem::path& file, std::string_view what) {
  if constexpr (std::is_same_v<T, bool>) {
    if (text != "on" && text != "off") {
      fail(file, 0, fmt::format("{}: '{}' is neither on nor off", what, excerpt(text)));
    }
    return text == "on";
  } else if constexpr (std::is_enum_v<T>) {
    if (const std::optional<T> kind = parse_kind<T>(text)) {
      return *kind;
    }
    fail(file, 0,
         fmt::format("{}: '{}' is not one of {}", what, excerpt(text),
                     fmt::join(kind_names<T>(), ", ")));
  } else if constexpr (std::is_floating_point_v<T>) {
    return parse_finite(text, file, 0, what);
  } else {
    return static_cast<T>(parse_count(text, file, 0, what, std::numeric_limits<T>::max()));
  }
}

/// The value of the record `name` in `meta`, or nullptr.
inline const std::string* find_record(const TableMeta& meta, std::string_view name) {
  for (const auto& record : meta.hyperparameters) {
    if (record.first == name) {
      return &record.second;
    }
  }
  return nullptr;
}

/// The value in degrees, with the fewest digits, that deg_to_rad turns into exactly `rad` (the
/// file holds radians, the config degrees: -2.5, not the double an ulp beside it).
inline double exact_degrees(double rad, const std::filesystem::path& file, std::string_view what) {
  for (int digits = 1; digits <= 17; ++digits) {
    const std::string text = fmt::format("{:.{}g}", rad_to_deg(rad), digits);
    double candidate = 0.0;
    std::from_chars(text.data(), text.data() + text.size(), candidate);  // not the locale's
    // One conversion back may be an ulp off: its neighbours too.
    for (int step = 0; step < 4 && deg_to_rad(candidate) != rad; ++step) {
      candidate = std::nextafter(candidate, deg_to_rad(candidate) < rad
                                                ? std::numeric_limits<double>::infinity()
                                                : -std::numeric_limits<double>::infinity());
    }
    if (deg_to_rad(candidate) == rad) {
      return candidate;
    }
  }
  fail(file, 0, fmt::format("{}: {} rad has no value in degrees that converts back", what, rad));
}
}  // namespace detail

/// A config read back from a learner file: what defines the learner as it was saved, and the
/// fields the file does not hold (an older file), which keep their defaults.
struct SavedConfig {
  LearnerConfig config;
  std::vector<std::string> notes;
};

/// The LearnerConfig a learner file was saved with (its name, edges, actions and every record).
/// Throws TableFileError naming the file and the record that cannot be read back.
inline SavedConfig learner_config_of(const TableMeta& meta, const std::filesystem::path& file) {
  SavedConfig out;
  LearnerConfig& c = out.config;
  c.name = meta.config_name;
  c.bin_edges_deg.clear();
  for (std::size_t i = 0; i < meta.bin_edges_rad.size(); ++i) {
    c.bin_edges_deg.push_back(
        detail::exact_degrees(meta.bin_edges_rad[i], file, fmt::format("bin edge {}", i)));
  }
  c.actions_deg_s.clear();
  for (std::size_t a = 0; a < meta.actions.size(); ++a) {
    const VelocityCommand& action = meta.actions[a];
    if (action.linear != meta.actions.front().linear) {
      detail::fail(file, 0,
                   fmt::format("action {} drives at {} m/s, action 0 at {}: a config has one speed",
                               a, action.linear, meta.actions.front().linear));
    }
    c.actions_deg_s.push_back(
        detail::exact_degrees(action.angular, file, fmt::format("action {}", a)));
  }
  c.speed_m_s = meta.actions.empty() ? c.speed_m_s : meta.actions.front().linear;
  for_each_learner_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if constexpr (!std::is_same_v<T, std::vector<double>>) {
      if (f.name.record == nullptr) {
        return;
      }
      const std::string* text = detail::find_record(meta, f.name.record);
      if (text == nullptr) {
        return;  // inactive when saved, or newer than the file: checked below
      }
      if (f.off_when_inactive && *text == "off") {
        c.guard.enabled = false;  // the one such record: recovery_steps off, the guard off
        return;
      }
      f.of(c) = detail::record_value<T>(*text, file, fmt::format("record {}", f.name.record));
    }
  });
  // The latency it was trained with is the robot's (an older file without it: not told).
  c.latency_told = detail::find_record(meta, learner_field_names("latency_s").record) != nullptr;
  // What the config writes must be what the file holds, record for record.
  const TableMeta rebuilt = learner_meta(c, meta.training_episodes);
  for (const auto& [key, value] : meta.hyperparameters) {
    const std::string* written = detail::find_record(rebuilt, key);
    if (written == nullptr || *written != value) {
      detail::fail(file, 0,
                   fmt::format("record {} = {} does not read back into a config (it gives {})", key,
                               detail::excerpt(value), written ? *written : "no such record"));
    }
  }
  for (const auto& [key, value] : rebuilt.hyperparameters) {
    if (detail::find_record(meta, key) == nullptr) {
      out.notes.push_back(fmt::format("{}: not in the file, the default {}", key, value));
    }
  }
  return out;
}

/// A learner restored from its file alone: the config it was saved with, and a trainer of the
/// type the program names holding its table, training-episode count, trim and lane damage.
template <class TrainerT>
struct LoadedLearner {
  LearnerConfig config;
  TrainerT trainer;
  std::vector<std::string> notes;  ///< fields the file does not hold, at their defaults
};

/// Loads `file` as a TrainerT (random_seed: its greedy tie-breaks). Throws TableFileError naming
/// the file when it is absent, invalid, or holds a learner TrainerT cannot be (naming the field).
template <class TrainerT>
LoadedLearner<TrainerT> load_learner(const std::filesystem::path& file,
                                     std::uint64_t random_seed = 0,
                                     const EpisodeSettings& episode = {}) {
  const LoadedTable loaded = load_table(file);
  SavedConfig saved = learner_config_of(loaded.meta, file);
  LoadedLearner<TrainerT> out{saved.config,
                              [&] {
                                try {
                                  return make_trainer<TrainerT>(saved.config, random_seed, episode);
                                } catch (const InvalidParameter& e) {
                                  detail::fail(file, 0, e.what());
                                }
                              }(),
                              std::move(saved.notes)};
  copy_table(loaded.table, out.trainer.table());
  detail::restore_learned(loaded.meta, out.trainer);
  return out;
}

}  // namespace qrecover::io
