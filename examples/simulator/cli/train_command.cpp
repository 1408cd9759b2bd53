#include "commands.hpp"

#include "qrecover_sim/route_drive.hpp"
#include "qrecover_sim/shuttle.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover_examples/trajectory_csv.hpp"

#include "qrecover/config/with_trainer.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/learner_store.hpp"
#include "qrecover/robot/lane_shield.hpp"
#include "qrecover/training/session.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace qrecover::sim::cli {
namespace {

void print_episode(const EpisodeSummary& s, std::size_t training_episodes,
                   const std::optional<std::size_t>& learned_at, double window_m) {
  const std::string window =
      s.window_steps > 0 ? fmt::format("{:6.1f} mm", 1000.0 * s.window_max_abs_cross_track_m)
                         : std::string("     - mm");
  const char* verdict = s.mode == EpisodeMode::evaluate ? (s.passed ? "pass" : "FAIL") : "-";
  const std::string learned = learned_at ? fmt::format("yes ({})", *learned_at) : "no";
  fmt::print(
      "episode {:4} {:<8}  trained {:4}  steps {:4} {:<10}  RMS {:6.1f} mm  max|xt| {:6.1f} mm  "
      "last {:g} m {}  {:<4}  learned {}{}\n",
      s.index + 1, to_string(s.mode), training_episodes, s.steps, to_string(s.end),
      1000.0 * s.rms_cross_track_m, 1000.0 * s.max_abs_cross_track_m, window_m, window, verdict,
      learned,
      s.shielded_steps > 0 ? fmt::format("  lane kept {} steps", s.shielded_steps) : std::string());
  std::fflush(stdout);
}

}  // namespace

int run_train(const TrainOptions& o, const LearnerConfig& config, const Scenario& scenario) {
  const bool record = !o.trajectory_csv.empty();
  // Held for the whole run: a second trainer on this table would silently lose training.
  std::optional<io::LearnerStore> store;
  if (!o.qtable.empty()) {
    store =
        io::LearnerStore::open(o.qtable, config,
                               {io::StoreUse::train, o.force_new,
                                o.use_other_speed ? io::OtherSpeed::use : io::OtherSpeed::refuse});
    for (const auto& stale : store->removed_temporaries()) {
      fmt::print("removed {}: a temporary file left by a save that was killed\n",
                 io::quoted_name(stale));
    }
  }
  const std::optional<Route> route = scenario_route(scenario);
  SimRobot robot(
      placed_at_start(scenario.sim_params(derive_seed(o.seed, o.run, robot_stream)), route));
  const TrainerParams params = trainer_params(config, scenario.episode_settings(record),
                                              derive_seed(o.seed, o.run, learner_stream));
  return with_trainer(config, params, [&](auto& trainer) {
    if (store) {
      const io::StoreStart start = store->start(trainer);
      if (start.backup) {
        fmt::print("--force-new: kept the old table as {}; starting fresh\n",
                   io::quoted_name(*start.backup));
      }
      if (start.restored) {
        fmt::print("loaded {} ({} training episodes so far)\n", io::quoted_name(o.qtable),
                   start.restored->training_episodes);
        for (const std::string& note : start.restored->notes) {
          fmt::print("note: {}\n", note);
        }
      }
    }
    if (!o.quiet) {
      fmt::print("training '{}' for {} {}{}, seed {}{}, greedy evaluation every {}{}\n",
                 config.name, o.episodes, scenario.unit(),
                 scenario.shuttle ? " (shuttle: turns on the spot, no reset)" : "", o.seed,
                 o.run == 0 ? std::string() : fmt::format(" run {}", o.run), o.eval_every,
                 o.eval_every == 0 ? " (never)" : "");
    }
    std::string csv(record ? trajectory_csv_header_with_truth : std::string_view());
    std::vector<Pose2D> truth;  // the true pose at each step of the episode, for the CSV
    bool change_reported = false;
    LatencyFitReport latency_report;
    const auto after = [&](const SessionEvent& event) {
      const EpisodeRecord& r = event.record;
      if (!change_reported && robot.damage_change_applied()) {
        change_reported = true;
        fmt::print("damage changed before training episode {}: bias now {} deg/s\n",
                   robot.training_episodes_begun(), scenario.bias_after_deg_s);
      }
      if (record) {
        append_trajectory_csv(csv, r, scenario.period_s, &truth);
        truth.clear();
      }
      if (!o.quiet) {
        print_episode(r.summary, trainer.training_episodes(), event.session.episodes_to_learn,
                      scenario.pass_window_m);
        if (const std::optional<std::string> line = detection_line(event.session)) {
          fmt::print("{}\n", *line);
        }
      }
      // Not hushed by --quiet: a latency told wrong is a setting to fix.
      if (const std::optional<std::string> line =
              latency_report.after_episode(trainer.lane().latency())) {
        fmt::print("{}: measure the latency and give it as --known-latency-s\n", *line);
      }
      if (store) {
        store->save(trainer);
      }
    };
    SessionParams session;
    session.episodes = o.episodes;
    session.eval_every = o.eval_every;
    session.evaluate_first = o.eval_untrained;
    session.damage_change_after = scenario.change_at_episode;  // for the detection delay
    EpisodeRecord episode;
    const auto run = [&](auto& io, const auto& path) {
      return run_session(trainer, io, path, session, episode, after, [&](const StepEvent&) {
        if (record) {
          truth.push_back(robot.true_pose());
        }
      });
    };
    std::string summary_turns;  // the shuttle's turns, for the summary
    const SessionResult result =
        drive_scenario(robot, scenario, route, derive_seed(o.seed, o.run, localization_stream),
                       [&](auto& io, const auto& path) {
                         if constexpr (std::is_same_v<std::decay_t<decltype(io)>, ShuttleRobot>) {
                           const SessionResult r = run(io, path);
                           summary_turns = fmt::format(
                               "; {} turns on the spot, {} timed out, max |cross-track| {:.1f} mm",
                               io.legs() > 0 ? io.legs() - 1 : 0, io.turns_timed_out(),
                               1000.0 * io.turn_max_abs_cross_track_m());
                           return r;
                         } else {
                           return run(io, path);
                         }
                       });
    if (record) {
      io::write_output_file(o.trajectory_csv, csv);
    }
    const std::optional<EpisodeSummary>& last = result.last_evaluation;
    fmt::print("summary: {} training {}, {} of {} evaluations passed; {}{}{}\n",
               trainer.training_episodes(), scenario.unit(), result.passed_evaluations,
               result.evaluations,
               result.episodes_to_learn ? fmt::format("learned after {} training {}",
                                                      *result.episodes_to_learn, scenario.unit())
                                        : std::string("not learned"),
               last ? fmt::format("; last evaluation {} with RMS {:.1f} mm over the last {:g} m",
                                  last->passed ? "passed" : "failed", 1000.0 * result.final_rms_m(),
                                  scenario.pass_window_m)
                    : std::string(),
               summary_turns);
    if (record) {
      fmt::print("wrote {}\n", io::quoted_name(o.trajectory_csv));
    }
    if (store) {
      fmt::print("saved {}\n", io::quoted_name(o.qtable));
    }
    return 0;
  });
}

}  // namespace qrecover::sim::cli
