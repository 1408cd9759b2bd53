// The experiment runner: many seeds of several learner configurations (and the PI baseline)
// on one scenario, spread over threads, summarised with the metrics of docs/metrics.md.
#pragma once

#include "qrecover_sim/scenario.hpp"

#include "qrecover_sim/pi_baseline.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover/training/statistics.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace qrecover::sim {

struct ExperimentOptions {
  std::vector<LearnerConfig> configs;
  Scenario scenario;
  std::size_t seeds = 100;
  std::size_t max_episodes = 30;
  std::size_t eval_every = 2;
  std::uint64_t base_seed = 1;
  unsigned threads = 0;  ///< 0: every core
  bool run_pi = true;
  bool trace_pi = false;  ///< keep every step of the first seed's PI run (PiRuns::first_steps)
  bool reopen_at_change = false;  ///< tell the learners when the damage changes (SessionParams)
  PiGains pi{};
};

/// A route's metrics per seed, of the last evaluation (empty unless --route).
struct RouteRuns {
  std::vector<double> away_from_corners_max_m;
  std::vector<double> corner_position_m;  ///< the worst corner of the evaluation (0: none)
  std::vector<double> corner_heading_rad;

  void assign(std::size_t seeds) {
    away_from_corners_max_m.assign(seeds, 0.0);
    corner_position_m.assign(seeds, 0.0);
    corner_heading_rad.assign(seeds, 0.0);
  }
  bool empty() const noexcept { return away_from_corners_max_m.empty(); }
};

/// What is kept of one configuration's runs. Whole numbers (episodes, passes, steps) are
/// counters and exact histograms, whatever the number of seeds; per seed only what exact
/// medians and quartiles of real numbers, and the mean's interval in seed order, need.
struct ConfigRuns {
  /// A per-seed count that was never reached (the seed did not learn, or did not re-adapt).
  static constexpr std::uint32_t not_reached = ~std::uint32_t{0};

  LearnerConfig config;
  stats::CountHistogram episodes_to_learn;      ///< over the seeds that learned
  std::vector<std::uint32_t> episodes_by_seed;  ///< per seed, or not_reached
  std::uint64_t forgot = 0;                     ///< seeds that learned and then failed
  std::vector<double> final_rms_m;              ///< per seed (docs/metrics.md)
  /// Per seed, the largest |cross-track| (m): in the first training episode, in all training
  /// episodes, and in every episode, evaluations too (docs/metrics.md).
  std::vector<double> first_training_max_m, training_max_m, max_m;
  /// Per seed, the largest |cross-track| of the true pose over the whole run (SimRobot).
  std::vector<double> true_max_m;
  /// The evaluations judged on the true pose (docs/metrics.md): the training episodes to the
  /// first that passed, and per seed the last one's RMS.
  stats::CountHistogram true_episodes_to_learn;
  std::vector<std::uint32_t> true_episodes_by_seed;  ///< per seed, or not_reached
  std::vector<double> true_final_rms_m;
  std::uint64_t final_passed = 0;
  stats::CountHistogram readapt_episodes;      ///< with a damage change only
  std::vector<std::uint32_t> readapt_by_seed;  ///< with a damage change only
  /// With change detection on only: per seed the detections, and the delay of the first after
  /// the change (episodes, steps; not_reached when none came); runs with a false alarm.
  std::vector<std::uint32_t> detections_by_seed, detect_episodes_by_seed, detect_steps_by_seed;
  std::uint64_t false_alarm_runs = 0;
  std::uint64_t steps = 0;
  /// The learning curve: per evaluation point, its training-episode count, how many seeds
  /// passed, and per seed the window RMS ([seed * points + point]) for exact quartiles.
  std::vector<std::size_t> training_episodes;
  std::vector<std::uint64_t> passed;
  std::vector<double> rms_m;

  /// On a route only (--route), per seed, of the last evaluation (docs/metrics.md).
  RouteRuns route;

  std::size_t seeds() const noexcept { return final_rms_m.size(); }
};

struct PiRuns {
  std::vector<double> final_rms_m;       ///< per seed
  std::vector<double> max_m;             ///< per seed, the largest |cross-track| of its one run
  std::vector<double> true_max_m;        ///< the same, of the true pose
  std::vector<double> true_final_rms_m;  ///< per seed, its run judged on the true pose
  RouteRuns route;                       ///< on a route only
  /// Every step of the first seed's run, with ExperimentOptions::trace_pi (state, action and
  /// reward 0: the PI has none).
  std::vector<StepRecord> first_steps;
  std::uint64_t final_passed = 0;
  std::uint64_t true_final_passed = 0;
  std::uint64_t steps = 0;
};

struct ExperimentResult {
  std::vector<ConfigRuns> configs;
  std::optional<PiRuns> pi;
  std::uint64_t steps = 0;
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  ///< process CPU time (all threads) while the runs ran
  unsigned threads = 1;
};

/// Called from the main thread about five times a second with (runs done, runs total).
using ProgressFn = std::function<void(std::size_t, std::size_t)>;

/// What run_experiment needs in memory for `options`, in bytes (saturating): the per-seed
/// results, the summaries' scratch and the curves' output; it refuses more than
/// experiment_max_result_bytes up front, naming the flag.
struct ExperimentMemory {
  std::uint64_t per_seed = 0;  ///< kept for every seed (all configurations and the PI baseline)
  std::uint64_t fixed = 0;     ///< histograms, curves and their output, whatever the seeds
  std::uint64_t total = 0;
};
ExperimentMemory experiment_memory(const ExperimentOptions& options) noexcept;
inline constexpr std::uint64_t experiment_max_result_bytes = std::uint64_t{1} << 30;

ExperimentResult run_experiment(const ExperimentOptions& options, const ProgressFn& progress = {});

nlohmann::json to_json(const ExperimentOptions& options, const ExperimentResult& result);
void print_table(std::ostream& out, const ExperimentOptions& options,
                 const ExperimentResult& result);

/// The scenario and a learner configuration as JSON (also used by `train`).
nlohmann::json scenario_json(const Scenario& s);
nlohmann::json config_json(const LearnerConfig& c);

}  // namespace qrecover::sim
