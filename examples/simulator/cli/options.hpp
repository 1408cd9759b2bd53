// Command-line flags shared by the subcommands: the scenario (damage and robot) and the
// learner hyperparameters. Every bad value is reported by CLI11 naming the flag.
#pragma once

#include "scenario.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover_sim/pi_baseline.hpp"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::sim::cli {

/// The most control steps an episode may take (--max-steps, and the length / (speed x period)
/// of an episode).
inline constexpr std::size_t max_steps_per_episode = 10000000;

/// What a trajectory CSV may grow to in memory before it is written at the end of training.
inline constexpr std::uint64_t max_trajectory_csv_bytes = std::uint64_t{1} << 30;

/// Damage and robot flags, written straight into a Scenario.
class ScenarioFlags {
public:
  void add_to(CLI::App& app);
  /// Cross-flag checks and derived fields after parsing; throws CLI::ValidationError naming
  /// the flag.
  void check();
  const Scenario& scenario() const noexcept { return scenario_; }

private:
  Scenario scenario_;
  std::size_t change_at_ = 0;
  CLI::Option* change_at_opt_ = nullptr;
  CLI::Option* bias_after_opt_ = nullptr;
  CLI::Option* ratio_after_opt_ = nullptr;
};

/// Learner hyperparameter overrides, applied on top of each named configuration.
class LearnerFlags {
public:
  void add_to(CLI::App& app);
  /// The named configuration with every given flag applied and speed set from the scenario.
  LearnerConfig apply(LearnerConfig base, const Scenario& scenario) const;
  /// Reads the comma lists and makes the cross-flag checks; throws CLI::ValidationError naming
  /// the flag.
  void check();

private:
  std::string bin_edges_text_, actions_text_;  ///< comma lists, read by check()
  std::vector<double> bin_edges_deg_, actions_deg_s_;
  double lookahead_ = 0.5, alpha_ = 0.1, alpha_start_ = 0.5, alpha_end_ = 0.1, alpha_step_ = 0.1;
  std::size_t alpha_every_ = 1;
  double omega_ = 1.0, alpha_min_ = 0.0, gamma_ = 0.0;
  std::size_t recovery_steps_ = 3;
  double eps_start_ = 0.3, eps_decay_ = 0.85, eps_min_ = 0.02;
  std::string explorer_, rate_, reward_, state_;
  double reward_scale_ = 5.0, known_latency_ = 0.0;
  bool predict_state_ = false, delay_reward_ = false, restore_best_ = false, tried_only_ = false;
  std::size_t greedy_after_ = 0;
  double count_bonus_ = 1.0, initial_value_ = 0.0;
  double trim_gain_ = 0.0, trim_window_ = 20.0, trim_limit_ = 30.0;
  std::string change_signal_;
  std::size_t change_window_ = 100;
  double change_threshold_ = 3.0, keep_visits_ = 0.0, keep_values_ = 0.5;

  CLI::Option *bins_opt_ = nullptr, *actions_opt_ = nullptr, *lookahead_opt_ = nullptr;
  CLI::Option *alpha_opt_ = nullptr, *alpha_start_opt_ = nullptr, *alpha_end_opt_ = nullptr;
  CLI::Option *alpha_step_opt_ = nullptr, *alpha_every_opt_ = nullptr, *omega_opt_ = nullptr;
  CLI::Option *alpha_min_opt_ = nullptr, *gamma_opt_ = nullptr, *recovery_opt_ = nullptr;
  CLI::Option *no_recovery_opt_ = nullptr, *eps_start_opt_ = nullptr, *eps_decay_opt_ = nullptr;
  CLI::Option *eps_min_opt_ = nullptr, *explorer_opt_ = nullptr, *rate_opt_ = nullptr;
  CLI::Option *reward_opt_ = nullptr, *reward_scale_opt_ = nullptr, *state_opt_ = nullptr;
  CLI::Option *known_latency_opt_ = nullptr, *predict_state_opt_ = nullptr;
  CLI::Option *delay_reward_opt_ = nullptr, *greedy_after_opt_ = nullptr;
  CLI::Option *restore_best_opt_ = nullptr, *tried_only_opt_ = nullptr;
  CLI::Option *count_bonus_opt_ = nullptr, *initial_value_opt_ = nullptr;
  CLI::Option *trim_gain_opt_ = nullptr, *trim_window_opt_ = nullptr, *trim_limit_opt_ = nullptr;
  CLI::Option *change_signal_opt_ = nullptr, *change_window_opt_ = nullptr;
  CLI::Option *change_threshold_opt_ = nullptr, *keep_visits_opt_ = nullptr;
  CLI::Option* keep_values_opt_ = nullptr;
};

/// PI baseline gains.
class PiFlags {
public:
  void add_to(CLI::App& app);
  const PiGains& gains() const noexcept { return gains_; }

private:
  PiGains gains_{};
};

/// The named configuration; throws CLI::ValidationError("--config", ...) listing the names.
LearnerConfig named_learner_or_throw(const std::string& name);

/// Throws CLI::ValidationError naming `flag` unless `file` can be an output (checked before
/// hours of training, not after): not empty, not a folder, in a folder that exists, a regular
/// file or a new name (io::output_target; with `streams` also /dev/null and this program's
/// standard output or error), and its folder takes a test file of `probe_bytes` (an
/// unwritable folder, a full disk, an over-long name: io::probe_output).
void require_output_file(const std::string& file, const char* flag, bool streams,
                         std::size_t probe_bytes);

/// Bytes to probe an output's folder with when its size is not known before the end.
inline constexpr std::size_t output_probe_bytes = std::size_t{64} << 10;

/// A file given to a flag; `file` empty means the flag was not given.
struct NamedFile {
  const char* flag;
  std::string file;
};

/// Throws CLI::ValidationError naming both flags when two of `files` are one file (the same
/// path, a hard link, a symbolic link): one output would destroy the other.
void require_distinct_files(const std::vector<NamedFile>& files);

/// A finite number in a range, in decimal (a subnormal like 1e-320 is a number; hex, inf and
/// nan are not); `lo_open`/`hi_open` exclude the bound.
CLI::Validator number_in(double lo, double hi, bool lo_open = false, bool hi_open = false);

/// A whole number in [lo, hi] in plain decimal: digits only, no sign, no leading zero, not
/// empty. CLI11 alone would read '-1' as 2^64 - 1, '0x10' as 16 and '010' as 8.
CLI::Validator count_in(std::uint64_t lo, std::uint64_t hi);

}  // namespace qrecover::sim::cli
