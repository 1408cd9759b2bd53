// qrecover-sim: train a simulated, damaged Magni, compare learners over many seeds, inspect
// saved tables. See docs/metrics.md for what the experiment numbers mean.
#include "commands.hpp"
#include "options.hpp"

#include "qrecover/config/presets.hpp"

#include "qrecover/error.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/learner_file.hpp"
#include "qrecover/io/table_lock.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

namespace {

std::string config_help() {
  std::string names;
  for (const std::string& n : qrecover::presets::names()) {
    names += names.empty() ? n : ", " + n;
  }
  return "Named learner configuration (" + names +
         "); basic = the seed's random actions, alpha 0.5 lowered by 0.1 every 2 training "
         "episodes to 0.1, gamma 0; optimized = least-visited action, alpha = 1/(1+n), gamma 0.5; "
         "best = ours (docs/results.md): count bonus on optimistic values, greedy among tried "
         "actions, "
         "combined-angle reward, latency handled by prediction and a delayed reward, learning "
         "re-opened when the TD errors reveal a damage change";
}

/// The main output must reach its reader: a write to standard output that failed (a full disk,
/// /dev/full, a closed descriptor) is an error with a message, never exit 0.
int check_standard_output(int status) {
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int error = errno;
  if (flushed && std::ferror(stdout) == 0) {
    return status;
  }
  fmt::print(stderr, "qrecover-sim: error: cannot write standard output{}\n",
             flushed || error == 0 ? std::string(": a write to it failed")
                                   : ": " + qrecover::io::detail::errno_text(error));
  return status == 0 ? 1 : status;
}

int run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) { return check_standard_output(run(argc, argv)); }

namespace {

int run(int argc, char** argv) {
  using namespace qrecover::sim;
  using namespace qrecover::sim::cli;

  CLI::App app{fmt::format(
      "qrecover-sim {}: a simulated Magni with damage learns by tabular Q-learning to drive a "
      "straight line.\nSubcommands: train (one robot, one line per episode), experiment (many "
      "seeds of several configurations, the PI baseline and summary statistics), inspect (print "
      "a saved Q table).",
      qrecover::version_string)};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(qrecover::version_string));

  // ---- train ----
  TrainOptions train;
  ScenarioFlags train_scenario;
  LearnerFlags train_learner;
  CLI::App* train_cmd = app.add_subcommand(
      "train",
      "Train one simulated robot: one progress line per episode (train or evaluate, RMS "
      "cross-track, pass, learned?)");
  train_cmd->add_option("--config", train.config, config_help())->capture_default_str();
  train_cmd->add_option("--episodes", train.episodes, "Training episodes to run")
      ->check(count_in(1, 10000000))
      ->capture_default_str();
  train_cmd->add_option("--seed", train.seed, "Seeds every random choice (robot and learner)")
      ->check(count_in(0, UINT64_MAX))
      ->capture_default_str();
  train_cmd
      ->add_option("--run", train.run,
                   "Replay run I of an experiment with the same --seed (its JSON's max_run names "
                   "the worst one); 0: run 0, as `experiment --seeds 1`")
      ->check(count_in(0, UINT64_MAX))
      ->capture_default_str();
  train_cmd
      ->add_option("--eval-every", train.eval_every,
                   "A greedy evaluation after every this many training episodes (0: never)")
      ->check(count_in(0, 1000000))
      ->capture_default_str();
  train_cmd->add_flag("--eval-untrained", train.eval_untrained,
                      "Also run a greedy evaluation before the first training episode");
  auto* qtable_option = train_cmd->add_option(
      "--qtable", train.qtable, "Load this table file when it exists; save it after every episode");
  train_cmd
      ->add_flag("--force-new", train.force_new,
                 "Do not load the --qtable file: keep it as FILE.bak and start a fresh table")
      ->needs(qtable_option);
  train_cmd
      ->add_flag("--use-other-speed", train.use_other_speed,
                 "Go on with a --qtable file learnt at another --speed: its turn rates at this "
                 "speed (saved at this speed); without it such a file is refused")
      ->needs(qtable_option);
  auto* csv_option =
      train_cmd->add_option("--trajectory-csv", train.trajectory_csv,
                            "Write every step (episode, mode, step, t, x, y, yaw, state, action, "
                            "reward, cross_track) to this CSV file");
  train_cmd->add_flag("--quiet", train.quiet, "Only the summary line");
  train_scenario.add_to(*train_cmd);
  train_learner.add_to(*train_cmd);

  // ---- experiment ----
  ExperimentOptions experiment;
  ExperimentFlags experiment_flags;
  ScenarioFlags experiment_scenario;
  LearnerFlags experiment_learner;
  PiFlags pi_flags;
  CLI::App* experiment_cmd = app.add_subcommand(
      "experiment",
      "Run many seeds of one or more configurations side by side (and the PI baseline) on all "
      "cores; print a table, or one JSON object with --json. Every run trains --max-episodes "
      "episodes; the metrics are defined in docs/metrics.md");
  experiment_cmd
      ->add_option("--config", experiment_flags.configs,
                   config_help() + "; repeat for several [default: all of them]")
      ->take_all();
  experiment_cmd->add_option("--seeds", experiment.seeds, "Seeds (independent runs) per config")
      ->check(count_in(1, 100000000))
      ->capture_default_str();
  experiment_cmd
      ->add_option("--max-episodes", experiment.max_episodes,
                   "Training episodes per run (every run trains this many)")
      ->check(count_in(1, 1000000))
      ->capture_default_str();
  experiment_cmd
      ->add_option("--eval-every", experiment.eval_every,
                   "A greedy evaluation after every this many training episodes (and after the "
                   "last)")
      ->check(count_in(1, 1000000))
      ->capture_default_str();
  experiment_cmd
      ->add_option("--seed", experiment.base_seed,
                   "Base seed; run i uses seeds derived from (base, i), whatever the threads")
      ->check(count_in(0, UINT64_MAX))
      ->capture_default_str();
  experiment_cmd->add_option("--threads", experiment.threads, "Worker threads (0: every core)")
      ->check(count_in(0, 1024))
      ->capture_default_str();
  experiment_cmd->add_flag("--json", experiment_flags.json,
                           "Print exactly one JSON object on stdout instead of the table");
  auto* json_file_option =
      experiment_cmd->add_option("--json-file", experiment_flags.json_file,
                                 "Also write the JSON object to this file (the table still goes to "
                                 "stdout unless --json)");
  auto* no_pi_option =
      experiment_cmd->add_flag("--no-pi", experiment_flags.no_pi, "Skip the PI baseline");
  auto* pi_csv_option = experiment_cmd->add_option(
      "--pi-trajectory-csv", experiment_flags.pi_trajectory_csv,
      "Write every step of the first seed's PI baseline run to this CSV file (the columns of "
      "train --trajectory-csv, mode pi)");
  auto* reopen_option = experiment_cmd->add_flag(
      "--reopen-at-change", experiment.reopen_at_change,
      "Tell the learners when the damage changes: they re-open learning then, as on a detection "
      "(needs --change-at-episode)");
  experiment_scenario.add_to(*experiment_cmd);
  experiment_learner.add_to(*experiment_cmd);
  pi_flags.add_to(*experiment_cmd);

  // ---- inspect ----
  std::string inspect_file;
  CLI::App* inspect_cmd = app.add_subcommand(
      "inspect", "Print a saved Q table with its visit counts; exit 0 only if the file is valid");
  inspect_cmd->add_option("FILE", inspect_file, "Table file written by train --qtable")->required();

  try {
    app.parse(argc, argv);
    if (train_cmd->parsed()) {
      train_scenario.check();
      train_learner.check();
      const Scenario& scenario = train_scenario.scenario();
      const qrecover::LearnerConfig config =
          train_learner.apply(named_learner_or_throw(train.config), scenario);
      require_distinct_files(
          {{"--qtable", train.qtable},
           {"--qtable's lock file", train.qtable.empty()
                                        ? std::string()
                                        : qrecover::io::lock_file_for(train.qtable).string()},
           {"--force-new's backup of --qtable",
            train.qtable.empty() || !train.force_new
                ? std::string()
                : qrecover::io::next_backup_name(train.qtable).string()},
           {"--trajectory-csv", train.trajectory_csv}});
      if (qtable_option->count() > 0) {
        // Before training, not after: the table must be one that can be saved and loaded, in a
        // folder that takes it.
        if (const auto problem = qrecover::io::learner_file_problem(config)) {
          throw CLI::ValidationError("--qtable", *problem);
        }
        require_output_file(train.qtable, "--qtable", false,
                            4096 + 46 * config.state_count() * config.action_count());
      }
      if (csv_option->count() > 0) {
        require_output_file(train.trajectory_csv, "--trajectory-csv", true, output_probe_bytes);
        // The CSV is held in memory until the end: refuse what could not be held (about 100
        // bytes a step, every episode at its step cap).
        const double episodes = static_cast<double>(train.episodes) *
                                    (1.0 + (train.eval_every > 0 ? 1.0 / train.eval_every : 0.0)) +
                                1.0;
        const double bytes = episodes * static_cast<double>(scenario.step_cap()) * 100.0;
        if (bytes > static_cast<double>(max_trajectory_csv_bytes)) {
          throw CLI::ValidationError(
              "--trajectory-csv",
              fmt::format("{} episodes of up to {} steps make up to {:.0f} MiB of CSV, more than "
                          "the {} MiB it may hold in memory: fewer --episodes or no CSV",
                          train.episodes, scenario.step_cap(), bytes / 1048576.0,
                          max_trajectory_csv_bytes >> 20));
        }
      }
      return run_train(train, config, scenario);
    }
    if (experiment_cmd->parsed()) {
      experiment_scenario.check();
      experiment_learner.check();
      if (json_file_option->count() > 0) {
        require_output_file(experiment_flags.json_file, "--json-file", true, output_probe_bytes);
      }
      if (pi_csv_option->count() > 0) {
        if (no_pi_option->count() > 0) {
          throw CLI::ValidationError("--pi-trajectory-csv",
                                     "needs the PI baseline: not with --no-pi");
        }
        require_output_file(experiment_flags.pi_trajectory_csv, "--pi-trajectory-csv", true,
                            output_probe_bytes);
        require_distinct_files({{"--json-file", experiment_flags.json_file},
                                {"--pi-trajectory-csv", experiment_flags.pi_trajectory_csv}});
        experiment.trace_pi = true;
      }
      experiment.scenario = experiment_scenario.scenario();
      if (reopen_option->count() > 0 && !experiment.scenario.change_at_episode) {
        throw CLI::ValidationError("--reopen-at-change", "needs --change-at-episode");
      }
      if (experiment_flags.configs.empty()) {
        experiment_flags.configs = qrecover::presets::names();
      }
      for (const std::string& name : experiment_flags.configs) {
        experiment.configs.push_back(
            experiment_learner.apply(named_learner_or_throw(name), experiment.scenario));
      }
      experiment.run_pi = !experiment_flags.no_pi;
      experiment.pi = pi_flags.gains();
      return run_experiment_command(experiment, experiment_flags);
    }
    if (inspect_cmd->parsed()) {
      return run_inspect(inspect_file);
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    // Not a bare std::bad_alloc: say what was being done, and on which file.
    const std::string& file = train_cmd->parsed() ? train.qtable : inspect_file;
    fmt::print(stderr, "qrecover-sim: error: out of memory while running '{}'{}\n",
               train_cmd->parsed()        ? "train"
               : experiment_cmd->parsed() ? "experiment"
                                          : "inspect",
               experiment_cmd->parsed() || file.empty()
                   ? std::string()
                   : fmt::format(" on {}", qrecover::io::quoted_name(file)));
    return 1;
  } catch (const qrecover::Error& e) {
    fmt::print(stderr, "qrecover-sim: error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "qrecover-sim: error: {}\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace
