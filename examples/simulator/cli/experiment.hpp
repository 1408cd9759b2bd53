// The experiment runner: many seeds of several learner configurations (and the PI baseline)
// on one scenario, spread over threads, summarised with the metrics of docs/metrics.md.
#pragma once

#include "scenario.hpp"

#include "qrecover_sim/pi_baseline.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover/training/statistics.hpp"

#include <nlohmann/json_fwd.hpp>

#include <atomic>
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
  bool reopen_at_change = false;  ///< tell the learners when the damage changes (SessionParams)
  PiGains pi{};
};

/// What one seed of one configuration did.
struct RunOutcome {
  std::optional<std::size_t> episodes_to_learn;
  bool forgot = false;       ///< a failed evaluation after the first pass
  double final_rms_m = 0.0;  ///< greedy RMS cross-track at the end (docs/metrics.md)
  bool final_passed = false;
  std::optional<std::size_t> readapt_episodes;
  std::size_t detections = 0;                ///< damage changes the learner detected
  std::size_t detections_before_change = 0;  ///< false alarms
  std::optional<std::size_t> detect_episodes, detect_steps;  ///< delay of the first after it
  std::uint64_t steps = 0;
};

/// Per evaluation point: the training-episode count and, per seed, pass and RMS.
struct Curves {
  std::vector<std::size_t> training_episodes;
  std::vector<std::uint8_t> passed;  ///< [seed * points + point]
  std::vector<double> rms_m;         ///< [seed * points + point], window RMS
};

struct ConfigRuns {
  LearnerConfig config;
  std::vector<RunOutcome> runs;
  Curves curves;
};

struct PiRuns {
  std::vector<double> final_rms_m;
  std::vector<std::uint8_t> final_passed;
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

/// What run_experiment keeps in memory for `options` (outcomes and curves of every run), in
/// bytes, saturating; run_experiment refuses more than experiment_max_result_bytes up front.
std::uint64_t experiment_result_bytes(const ExperimentOptions& options) noexcept;
inline constexpr std::uint64_t experiment_max_result_bytes = std::uint64_t{1} << 30;

ExperimentResult run_experiment(const ExperimentOptions& options, const ProgressFn& progress = {});

nlohmann::json to_json(const ExperimentOptions& options, const ExperimentResult& result);
void print_table(std::ostream& out, const ExperimentOptions& options,
                 const ExperimentResult& result);

/// The scenario and a learner configuration as JSON (also used by `train`).
nlohmann::json scenario_json(const Scenario& s);
nlohmann::json config_json(const LearnerConfig& c);

}  // namespace qrecover::sim
