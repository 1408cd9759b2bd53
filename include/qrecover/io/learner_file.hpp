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
#include <utility>
#include <vector>

namespace qrecover::io {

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
  auto& h = m.hyperparameters;
  h.emplace_back("explorer", to_string(c.explorer));
  if (c.explorer == ExplorerKind::epsilon_greedy) {
    h.emplace_back("epsilon_start", fmt::format("{}", c.epsilon.start));
    h.emplace_back("epsilon_decay", fmt::format("{}", c.epsilon.decay));
    h.emplace_back("epsilon_min", fmt::format("{}", c.epsilon.min));
  }
  if (c.explorer == ExplorerKind::count_bonus || c.explorer == ExplorerKind::directed) {
    h.emplace_back("count_bonus", fmt::format("{}", c.count_bonus.bonus));
  }
  h.emplace_back("initial_value", fmt::format("{}", c.initial_value));
  h.emplace_back("rate", to_string(c.rate));
  switch (c.rate) {
    case RateKind::constant:
      h.emplace_back("alpha", fmt::format("{}", c.constant_rate.value));
      break;
    case RateKind::episode_decay:
      h.emplace_back("alpha_start", fmt::format("{}", c.decay_rate.start));
      h.emplace_back("alpha_end", fmt::format("{}", c.decay_rate.end));
      h.emplace_back("alpha_step", fmt::format("{}", c.decay_rate.decrement));
      h.emplace_back("alpha_every_episodes", fmt::format("{}", c.decay_rate.every_episodes));
      break;
    case RateKind::visit_count:
      h.emplace_back("omega", fmt::format("{}", c.visit_rate.omega));
      h.emplace_back("alpha_min", fmt::format("{}", c.visit_rate.alpha_min));
      break;
  }
  h.emplace_back("gamma", fmt::format("{}", c.gamma));
  h.emplace_back("lookahead_m", fmt::format("{}", c.lookahead_m));
  h.emplace_back("reward", to_string(c.reward));
  if (c.reward == RewardKind::combined_angle) {
    h.emplace_back("reward_scale_deg", fmt::format("{}", c.reward_scale_deg));
  }
  h.emplace_back("recovery_steps",
                 c.recovery_enabled ? fmt::format("{}", c.recovery_steps) : std::string("off"));
  h.emplace_back("state", to_string(c.state));
  h.emplace_back("latency_s", fmt::format("{}", c.latency_s));
  const auto on_off = [](bool b) { return std::string(b ? "on" : "off"); };
  h.emplace_back("predict_state", on_off(c.predict_state));
  h.emplace_back("delay_reward", on_off(c.delay_reward));
  h.emplace_back("exploit_tried_only", on_off(c.exploit_tried_only));
  h.emplace_back("greedy_after_passes", fmt::format("{}", c.greedy_after_passes));
  h.emplace_back("restore_best", on_off(c.restore_best));
  if (c.trim_gain > 0.0) {
    h.emplace_back("trim_gain", fmt::format("{}", c.trim_gain));
    h.emplace_back("trim_window_deg", fmt::format("{}", c.trim_window_deg));
    h.emplace_back("trim_limit_deg_s", fmt::format("{}", c.trim_limit_deg_s));
  }
  h.emplace_back("change_signal", to_string(c.adaptation.signal));
  if (c.adaptation.enabled()) {
    h.emplace_back("change_window_steps", fmt::format("{}", c.adaptation.window_steps));
    h.emplace_back("change_threshold", fmt::format("{}", c.adaptation.threshold));
    h.emplace_back("reopen_keep_visits", fmt::format("{}", c.adaptation.keep_visits));
    h.emplace_back("reopen_keep_values", fmt::format("{}", c.adaptation.keep_values));
  }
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
  if (trainer.params().learning.gamma != c.gamma) {
    problems.push_back(fmt::format("gamma is {} in the config, {} in the trainer", c.gamma,
                                   trainer.params().learning.gamma));
  }
  if (trainer.params().angle.lookahead_m != c.lookahead_m) {
    problems.push_back(fmt::format("lookahead_m is {} in the config, {} in the trainer",
                                   c.lookahead_m, trainer.params().angle.lookahead_m));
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
