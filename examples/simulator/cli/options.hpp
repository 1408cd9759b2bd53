// Command-line flags shared by the subcommands: the scenario (damage and robot) and the
// learner hyperparameters. Every bad value is reported by CLI11 naming the flag.
#pragma once

#include "scenario.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover_sim/pi_baseline.hpp"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::sim::cli {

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
};

/// Learner hyperparameter overrides, applied on top of each named configuration.
class LearnerFlags {
public:
  void add_to(CLI::App& app);
  /// The named configuration with every given flag applied and speed set from the scenario.
  LearnerConfig apply(LearnerConfig base, const Scenario& scenario) const;
  /// Cross-flag checks; throws CLI::ValidationError naming the flag.
  void check() const;

private:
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

/// Throws CLI::ValidationError naming `flag` unless `file` could be created: its folder exists
/// and it is not itself a folder (checked before hours of training, not after).
void require_writable_file(const std::string& file, const char* flag);

/// A finite number in a range; `lo_open`/`hi_open` exclude the bound.
CLI::Validator number_in(double lo, double hi, bool lo_open = false, bool hi_open = false);

}  // namespace qrecover::sim::cli
