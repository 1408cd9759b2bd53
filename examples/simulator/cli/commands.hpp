// The qrecover-sim subcommands.
#pragma once

#include "experiment.hpp"
#include "qrecover_sim/scenario.hpp"

#include "qrecover/config/learner_config.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::sim::cli {

struct TrainOptions {
  std::string config = "basic";
  std::size_t episodes = 10;
  std::uint64_t seed = 1;
  std::uint64_t run = 0;  ///< replays run `run` of an experiment with --seed `seed`
  std::size_t eval_every = 2;
  bool eval_untrained = false;
  std::string qtable;
  bool force_new = false;        ///< keep an existing --qtable file as FILE.bak, start fresh
  bool use_other_speed = false;  ///< go on with a --qtable file learnt at another --speed
  std::string trajectory_csv;
  bool quiet = false;
};

/// Returns the process exit code.
int run_train(const TrainOptions& options, const LearnerConfig& config, const Scenario& scenario);

struct ExperimentFlags {
  std::vector<std::string> configs;
  bool json = false;
  std::string json_file;  ///< also write the JSON object here (atomically)
  bool no_pi = false;
  /// The first seed's PI run, every step, in the trajectory CSV's columns (mode "pi").
  std::string pi_trajectory_csv;
};

int run_experiment_command(const ExperimentOptions& options, const ExperimentFlags& flags);

int run_inspect(const std::string& file);

}  // namespace qrecover::sim::cli
