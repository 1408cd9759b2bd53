#include "commands.hpp"
#include "qrecover_sim/table_store.hpp"

#include "qrecover_sim/learner_factory.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover/io/atomic_file.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <iterator>
#include <optional>

namespace qrecover::sim::cli {
namespace {

constexpr const char* csv_header = "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track\n";

void append_csv(fmt::memory_buffer& csv, const EpisodeRecord& record, double period_s) {
  const EpisodeSummary& s = record.summary;
  for (const StepRecord& r : record.steps) {
    fmt::format_to(std::back_inserter(csv),
                   "{},{},{},{:.6g},{:.9g},{:.9g},{:.9g},{},{},{},{:.9g}\n", s.index,
                   to_string(s.mode), r.step, static_cast<double>(r.step + 1) * period_s, r.pose.x,
                   r.pose.y, r.pose.yaw, r.state, r.action, r.reward, r.cross_track);
  }
}

void print_episode(const EpisodeSummary& s, std::size_t training_episodes,
                   const std::optional<std::size_t>& learned_at, double window_m) {
  const std::string window =
      s.window_steps > 0 ? fmt::format("{:6.1f} mm", 1000.0 * s.window_max_abs_cross_track_m)
                         : std::string("     - mm");
  const char* verdict = s.mode == EpisodeMode::evaluate ? (s.passed ? "pass" : "FAIL") : "-";
  const std::string learned = learned_at ? fmt::format("yes ({})", *learned_at) : "no";
  fmt::print(
      "episode {:4} {:<8}  trained {:4}  steps {:4} {:<10}  RMS {:6.1f} mm  "
      "max|xt| last {} m {}  {:<4}  learned {}\n",
      s.index + 1, to_string(s.mode), training_episodes, s.steps, to_string(s.end),
      1000.0 * s.rms_cross_track_m, window_m, window, verdict, learned);
  std::fflush(stdout);
}

}  // namespace

int run_train(const TrainOptions& o, const LearnerConfig& config, const Scenario& scenario) {
  const bool record = !o.trajectory_csv.empty();
  SimRobot robot(scenario.sim_params(derive_seed(o.seed, 0, robot_stream)));
  const TrainerParams params = trainer_params(config, scenario.episode_settings(record),
                                              derive_seed(o.seed, 0, learner_stream));
  return with_trainer(config, params, [&](auto& trainer) {
    if (!o.qtable.empty() && o.force_new) {
      if (const auto backup = backup_existing_table(o.qtable)) {
        fmt::print("--force-new: kept the old table as {}; starting fresh\n", backup->string());
      }
    } else if (!o.qtable.empty() && load_table_into(o.qtable, config, trainer)) {
      fmt::print("loaded {} ({} training episodes so far)\n", o.qtable,
                 trainer.training_episodes());
    }
    if (!o.quiet) {
      fmt::print("training '{}' for {} episodes, seed {}, greedy evaluation every {}{}\n",
                 config.name, o.episodes, o.seed, o.eval_every,
                 o.eval_every == 0 ? " (never)" : "");
    }
    const StraightLine path = Scenario::path();
    fmt::memory_buffer csv;
    if (record) {
      fmt::format_to(std::back_inserter(csv), "{}", csv_header);
    }
    EpisodeRecord episode;
    std::optional<std::size_t> learned_at;
    std::size_t evaluations = 0;
    std::size_t passes = 0;
    std::optional<EpisodeSummary> last_evaluation;
    bool change_reported = false;
    const auto after = [&](const EpisodeRecord& r) {
      if (!change_reported && robot.damage_change_applied()) {
        change_reported = true;
        fmt::print("damage changed before training episode {}: bias now {} deg/s\n",
                   robot.training_episodes_begun(), scenario.bias_after_deg_s);
      }
      if (record) {
        append_csv(csv, r, scenario.period_s);
      }
      if (r.summary.mode == EpisodeMode::evaluate) {
        ++evaluations;
        passes += r.summary.passed ? 1U : 0U;
        if (r.summary.passed && !learned_at) {
          learned_at = trainer.training_episodes();
        }
        last_evaluation = r.summary;
      }
      if (!o.quiet) {
        print_episode(r.summary, trainer.training_episodes(), learned_at, scenario.pass_window_m);
      }
      if (!o.qtable.empty()) {
        save_table_from(o.qtable, config, trainer);
      }
    };
    if (o.eval_untrained) {
      trainer.run_episode(robot, path, EpisodeMode::evaluate, episode);
      after(episode);
    }
    for (std::size_t i = 0; i < o.episodes; ++i) {
      trainer.run_episode(robot, path, EpisodeMode::train, episode);
      after(episode);
      if (o.eval_every > 0 && trainer.training_episodes() % o.eval_every == 0) {
        trainer.run_episode(robot, path, EpisodeMode::evaluate, episode);
        after(episode);
      }
    }
    if (record) {
      io::write_file_atomically(o.trajectory_csv, std::string_view(csv.data(), csv.size()));
    }
    fmt::print("summary: {} training episodes, {} of {} evaluations passed; {}{}\n",
               trainer.training_episodes(), passes, evaluations,
               learned_at ? fmt::format("learned after {} training episodes", *learned_at)
                          : std::string("not learned"),
               last_evaluation
                   ? fmt::format("; last evaluation {} with RMS {:.1f} mm over the last {} m",
                                 last_evaluation->passed ? "passed" : "failed",
                                 1000.0 * (last_evaluation->window_steps > 0
                                               ? last_evaluation->window_rms_cross_track_m
                                               : last_evaluation->rms_cross_track_m),
                                 scenario.pass_window_m)
                   : std::string());
    if (record) {
      fmt::print("wrote {}\n", o.trajectory_csv);
    }
    if (!o.qtable.empty()) {
      fmt::print("saved {}\n", o.qtable);
    }
    return 0;
  });
}

}  // namespace qrecover::sim::cli
