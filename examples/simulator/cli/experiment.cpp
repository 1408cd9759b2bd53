// The experiment runner: every configuration on every seed, in parallel, into ConfigRuns (the
// JSON and the table are experiment_report.cpp's).
#include "experiment.hpp"
#include "qrecover_sim/route_drive.hpp"
#include "qrecover_sim/shuttle.hpp"

#include "qrecover_sim/sim_robot.hpp"
#include "qrecover_sim/truth.hpp"

#include "qrecover/config/with_trainer.hpp"
#include "qrecover/training/session.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <mutex>
#include <new>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>

namespace qrecover::sim {
namespace {

/// What one seed of one configuration did, before it is folded into its ConfigRuns: the
/// session's metrics, and the steps of all its episodes.
struct RunOutcome {
  SessionResult session;
  std::uint64_t steps = 0;
  double turn_max_m = 0.0;  ///< the shuttle's turns between legs (0 without --shuttle)
  double true_max_m = 0.0;  ///< of the true pose, the whole run
  /// The evaluations judged on the true pose: the training episodes before the first that
  /// passed, and the last one's RMS.
  std::optional<std::size_t> true_episodes_to_learn;
  double true_final_rms_m = 0.0;
  RouteEpisodeMetrics route;  ///< the last evaluation's, on a route
};

/// One seed's route metrics into its slots (nothing off a route).
void keep_route_metrics(RouteRuns& runs, std::size_t seed, const RouteEpisodeMetrics& m) {
  if (runs.empty()) {
    return;
  }
  runs.away_from_corners_max_m[seed] = m.away_from_corners_max_m;
  runs.corner_position_m[seed] = m.corner.position_m;
  runs.corner_heading_rad[seed] = m.corner.heading_rad;
}

/// What a run's robot says of the route it drove (nothing but on a route).
template <class Io>
void read_route_metrics(const Io& io, RouteEpisodeMetrics& out) {
  if constexpr (is_route_robot_v<Io>) {
    out = io.evaluation();
  }
}

/// The protocol of one seed: max_episodes training episodes, a greedy evaluation after every
/// eval_every-th and after the last; the metrics come from the session. No allocation per step
/// or per episode.
template <class TrainerT, class Robot, class PathT>
void drive_learner(TrainerT& trainer, Robot& robot, const SimRobot& sim, const PathT& path,
                   const ExperimentOptions& o, RunOutcome& out, std::uint8_t* passed_row,
                   double* rms_row) {
  SessionParams session;
  session.episodes = o.max_episodes;
  session.eval_every = o.eval_every;
  session.evaluate_last = true;
  session.damage_change_after = o.scenario.change_at_episode;
  session.reopen_at_change = o.reopen_at_change;
  std::size_t point = 0;
  EpisodeRecord record;
  TrueTrack<PathT> truth(sim, path, o.scenario.episode_settings(false).pass,
                         o.scenario.episode_length_m);
  const auto on_episode = [&](const SessionEvent& event) {
    const EpisodeSummary& s = event.record.summary;
    out.steps += s.steps;
    if (event.role == EpisodeRole::scheduled_evaluation) {
      passed_row[point] = s.passed ? 1U : 0U;
      rms_row[point] = evaluation_rms_m(s);
      ++point;
    }
    const EpisodeSummary true_s = truth.finish(s);
    if (event.role != EpisodeRole::training) {  // an evaluation, as the session counts them
      out.true_final_rms_m = evaluation_rms_m(true_s);
      if (true_s.passed && !out.true_episodes_to_learn) {
        out.true_episodes_to_learn = trainer.training_episodes();
      }
    }
  };
  out.session = run_session(trainer, robot, path, session, record, on_episode,
                            [&](const StepEvent& step) { truth.step(step.shielded); });
}

std::uint32_t per_seed_count(const std::optional<std::size_t>& v) {
  return v ? static_cast<std::uint32_t>(*v) : ConfigRuns::not_reached;
}

/// Folds one seed's outcome into its configuration's counters (under the caller's lock; the
/// per-seed slots are the seed's own).
void fold(ConfigRuns& runs, std::size_t seed, const RunOutcome& outcome,
          const std::uint8_t* passed_row) {
  const SessionResult& r = outcome.session;
  runs.episodes_by_seed[seed] = per_seed_count(r.episodes_to_learn);
  if (r.episodes_to_learn) {
    runs.episodes_to_learn.add(*r.episodes_to_learn);
    runs.forgot += r.forgot() ? 1U : 0U;
  }
  runs.final_rms_m[seed] = r.final_rms_m();
  runs.first_training_max_m[seed] = r.first_training_max_cross_track_m.value_or(0.0);
  runs.training_max_m[seed] = r.training_max_cross_track_m;
  runs.max_m[seed] = std::max(r.max_cross_track_m, outcome.turn_max_m);
  runs.true_max_m[seed] = outcome.true_max_m;
  runs.true_episodes_by_seed[seed] = per_seed_count(outcome.true_episodes_to_learn);
  if (outcome.true_episodes_to_learn) {
    runs.true_episodes_to_learn.add(*outcome.true_episodes_to_learn);
  }
  runs.true_final_rms_m[seed] = outcome.true_final_rms_m;
  keep_route_metrics(runs.route, seed, outcome.route);
  runs.final_passed += r.final_passed() ? 1U : 0U;
  if (!runs.readapt_by_seed.empty()) {
    runs.readapt_by_seed[seed] = per_seed_count(r.readapt_episodes);
    if (r.readapt_episodes) {
      runs.readapt_episodes.add(*r.readapt_episodes);
    }
  }
  if (!runs.detections_by_seed.empty()) {
    runs.detections_by_seed[seed] = static_cast<std::uint32_t>(
        std::min<std::size_t>(r.detections, ConfigRuns::not_reached - 1));
    runs.detect_episodes_by_seed[seed] = per_seed_count(r.detect_episodes);
    runs.detect_steps_by_seed[seed] = per_seed_count(r.detect_steps);
    runs.false_alarm_runs += r.detections_before_change > 0 ? 1U : 0U;
  }
  runs.steps += outcome.steps;
  for (std::size_t k = 0; k < runs.passed.size(); ++k) {
    runs.passed[k] += passed_row[k];
  }
}

std::size_t evaluation_points(const ExperimentOptions& o) {
  return o.eval_every == 0 ? 0 : o.max_episodes / o.eval_every;
}

/// Runs `fn`; an out-of-memory in it becomes an Error saying what was being done.
template <class Fn, class What>
decltype(auto) naming_out_of_memory(const What& what, Fn&& fn) {
  try {
    return fn();
  } catch (const std::bad_alloc&) {
    throw Error(fmt::format("out of memory while {}", what()));
  }
}

}  // namespace

ExperimentMemory experiment_memory(const ExperimentOptions& o) noexcept {
  constexpr std::uint64_t max = ~std::uint64_t{0};
  const auto mul = [](std::uint64_t a, std::uint64_t b) {
    return a != 0 && b > max / a ? max : a * b;
  };
  const auto add = [](std::uint64_t a, std::uint64_t b) { return b > max - a ? max : a + b; };
  const std::uint64_t points = evaluation_points(o);
  const std::uint64_t configs = o.configs.size();
  // Per seed and configuration: the final RMS, reported and true, the four excursions, the
  // episodes to learn, reported and true (and to re-adapt) and the RMS at every evaluation; the
  // PI baseline's final RMS, reported and true, and excursions; the summaries' sorted copies of
  // one column of doubles (two at a time).
  // With change detection, three more counts (detections and their delay).
  const std::uint64_t per_config =
      add(6 * sizeof(double) + sizeof(std::uint32_t) * (o.scenario.change_at_episode ? 3 : 2),
          mul(points, sizeof(double)));
  std::uint64_t detecting = 0;
  for (const LearnerConfig& c : o.configs) {
    detecting += c.adaptation.enabled() ? 1U : 0U;
  }
  ExperimentMemory m;
  m.per_seed = add(add(add(mul(configs, per_config), mul(detecting, 3 * sizeof(std::uint32_t))),
                       o.run_pi ? 4 * sizeof(double) : 0),
                   2 * sizeof(double));
  // Per configuration: three histograms of the episodes, the curve's counters and its JSON
  // output (ten numbers a point, about 48 bytes each as a value and as text).
  m.fixed = mul(configs, add(mul(add(o.max_episodes, 1), 3 * sizeof(std::uint64_t)),
                             mul(points, 2 * sizeof(std::uint64_t) + 10 * 48)));
  m.total = add(mul(m.per_seed, o.seeds), m.fixed);
  return m;
}

ExperimentResult run_experiment(const ExperimentOptions& o, const ProgressFn& progress) {
  require_parameter(o.seeds >= 1, "--seeds", o.seeds, "must be >= 1");
  require_parameter(o.max_episodes >= 1 && o.max_episodes < ConfigRuns::not_reached,
                    "--max-episodes", o.max_episodes,
                    fmt::format("must be in [1, {}]", ConfigRuns::not_reached - 1));
  require_parameter(o.eval_every >= 1, "--eval-every", o.eval_every, "must be >= 1");
  const std::size_t points = evaluation_points(o);
  // Up front, not gigabytes later: what is kept per seed, and the curves' size, are known now.
  if (const ExperimentMemory need = experiment_memory(o);
      need.total > experiment_max_result_bytes) {
    const std::string what = fmt::format(
        "{} seeds need {} MiB of results ({} bytes a seed: the final RMS and episodes of {} "
        "configurations{}, and the RMS at each of their {} evaluations (--max-episodes {} / "
        "--eval-every {}), kept for exact medians and quartiles; {} MiB of histograms and "
        "curves), more than {} MiB",
        o.seeds, need.total >> 20, need.per_seed, o.configs.size(),
        o.run_pi ? " and the PI baseline" : "", points, o.max_episodes, o.eval_every,
        need.fixed >> 20, experiment_max_result_bytes >> 20);
    if (need.fixed > experiment_max_result_bytes / 2) {
      throw_invalid_parameter("--eval-every", o.eval_every,
                              what +
                                  ": use fewer evaluations (a larger --eval-every or fewer "
                                  "--max-episodes)");
    }
    throw_invalid_parameter("--seeds", o.seeds,
                            what + ": use fewer seeds, or fewer evaluations (--eval-every)");
  }
  for (const LearnerConfig& c : o.configs) {
    c.validate();
  }
  // Fail before starting threads if the scenario is unusable; the route is read once.
  (void)o.scenario.sim_params(0);
  const std::optional<Route> route = scenario_route(o.scenario);

  // Every per-seed slot is taken now: an out-of-memory comes before any run, and says so.
  ExperimentResult result = naming_out_of_memory(
      [&] {
        return fmt::format("keeping the results of {} seeds ({} MiB) for --seeds {}", o.seeds,
                           experiment_memory(o).total >> 20, o.seeds);
      },
      [&] {
        ExperimentResult r;
        for (const LearnerConfig& c : o.configs) {
          ConfigRuns runs;
          runs.config = c;
          runs.episodes_to_learn = stats::CountHistogram(o.max_episodes);
          runs.episodes_by_seed.assign(o.seeds, ConfigRuns::not_reached);
          runs.final_rms_m.assign(o.seeds, 0.0);
          runs.first_training_max_m.assign(o.seeds, 0.0);
          runs.training_max_m.assign(o.seeds, 0.0);
          runs.max_m.assign(o.seeds, 0.0);
          runs.true_max_m.assign(o.seeds, 0.0);
          runs.true_episodes_to_learn = stats::CountHistogram(o.max_episodes);
          runs.true_episodes_by_seed.assign(o.seeds, ConfigRuns::not_reached);
          runs.true_final_rms_m.assign(o.seeds, 0.0);
          if (o.scenario.drives_route()) {
            runs.route.assign(o.seeds);
          }
          if (o.scenario.change_at_episode) {
            runs.readapt_episodes = stats::CountHistogram(o.max_episodes);
            runs.readapt_by_seed.assign(o.seeds, ConfigRuns::not_reached);
          }
          if (c.adaptation.enabled()) {
            runs.detections_by_seed.assign(o.seeds, 0U);
            runs.detect_episodes_by_seed.assign(o.seeds, ConfigRuns::not_reached);
            runs.detect_steps_by_seed.assign(o.seeds, ConfigRuns::not_reached);
          }
          for (std::size_t k = 1; k <= points; ++k) {
            runs.training_episodes.push_back(k * o.eval_every);
          }
          runs.passed.assign(points, 0U);
          runs.rms_m.assign(o.seeds * points, 0.0);
          r.configs.push_back(std::move(runs));
        }
        if (o.run_pi) {
          PiRuns pi;
          pi.final_rms_m.assign(o.seeds, 0.0);
          pi.max_m.assign(o.seeds, 0.0);
          pi.true_max_m.assign(o.seeds, 0.0);
          pi.true_final_rms_m.assign(o.seeds, 0.0);
          if (o.scenario.drives_route()) {
            pi.route.assign(o.seeds);
          }
          r.pi = std::move(pi);
        }
        return r;
      });

  const EpisodeSettings episode = o.scenario.episode_settings(false);
  PiEpisodeSettings pi_settings;
  pi_settings.speed_m_s = o.scenario.speed_m_s;
  pi_settings.period_s = o.scenario.period_s;
  pi_settings.episode_length_m = o.scenario.episode_length_m;
  pi_settings.max_steps = episode.max_steps;
  pi_settings.pass = episode.pass;
  if (!o.configs.empty()) {
    pi_settings.angle = o.configs.front().angle;
  }

  // Jobs in seed-major order (the configurations side by side in the progress), by index: the
  // last of a seed's jobs is the PI baseline's.
  const std::size_t jobs_per_seed = o.configs.size() + (o.run_pi ? 1 : 0);
  const std::size_t jobs = o.seeds * jobs_per_seed;
  std::mutex mutex;  // guards the counters and histograms, and `error`
  const auto run_job = [&](std::size_t job, std::vector<std::uint8_t>& passed_row) {
    const std::size_t seed = job / jobs_per_seed;
    const std::size_t config = job % jobs_per_seed;
    const std::uint64_t robot_seed = derive_seed(o.base_seed, seed, robot_stream);
    const std::uint64_t localization_seed = derive_seed(o.base_seed, seed, localization_stream);
    if (config == o.configs.size()) {
      // The PI baseline does not learn: one episode with the damage the learners end with.
      SimRobot robot(
          placed_at_start(o.scenario.sim_params(robot_seed, /*final_damage=*/true), route));
      PiController pi(o.pi, o.scenario.period_s);
      EpisodeSummary true_s;  // the PI's run judged on the true pose
      const EpisodeSummary s = drive_scenario(
          robot, o.scenario, route, localization_seed,
          [&](auto& io, const auto& path) {
            TrueTrack<std::decay_t<decltype(path)>> truth(robot, path, pi_settings.pass,
                                                          pi_settings.episode_length_m);
            const bool trace = o.trace_pi && seed == 0;
            const EpisodeSummary summary = run_pi_episode(
                io, path, pi, pi_settings, 0, [&](const Pose2D& pose, double cross_track, double) {
                  truth.step();
                  if (trace) {
                    StepRecord r;
                    r.step = result.pi->first_steps.size();
                    r.pose = pose;
                    r.cross_track = cross_track;
                    result.pi->first_steps.push_back(r);
                  }
                });
            true_s = truth.finish(summary);
            RouteEpisodeMetrics m;
            read_route_metrics(io, m);
            keep_route_metrics(result.pi->route, seed, m);
            return summary;
          },
          /*gap_after_turn=*/false);
      result.pi->final_rms_m[seed] = evaluation_rms_m(s);
      result.pi->true_final_rms_m[seed] = evaluation_rms_m(true_s);
      result.pi->max_m[seed] = s.max_abs_cross_track_m;
      result.pi->true_max_m[seed] = robot.true_max_abs_cross_track_m();
      const std::lock_guard<std::mutex> lock(mutex);
      result.pi->final_passed += s.passed ? 1U : 0U;
      result.pi->true_final_passed += true_s.passed ? 1U : 0U;
      result.pi->steps += s.steps;
      return;
    }
    ConfigRuns& runs = result.configs[config];
    SimRobot robot(placed_at_start(o.scenario.sim_params(robot_seed), route));
    const TrainerParams params =
        trainer_params(runs.config, episode, derive_seed(o.base_seed, seed, learner_stream));
    RunOutcome outcome;
    with_trainer(runs.config, params, [&](auto& trainer) {
      double* rms_row = runs.rms_m.data() + seed * points;
      drive_scenario(robot, o.scenario, route, localization_seed, [&](auto& io, const auto& path) {
        drive_learner(trainer, io, robot, path, o, outcome, passed_row.data(), rms_row);
        read_route_metrics(io, outcome.route);
        if constexpr (std::is_same_v<std::decay_t<decltype(io)>, ShuttleRobot>) {
          outcome.turn_max_m = io.turn_max_abs_cross_track_m();
        }
      });
    });
    outcome.true_max_m = robot.true_max_abs_cross_track_m();
    const std::lock_guard<std::mutex> lock(mutex);
    fold(runs, seed, outcome, passed_row.data());
  };

  unsigned threads = o.threads > 0 ? o.threads : std::max(1U, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, jobs));
  result.threads = threads;

  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::condition_variable finished;

  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const auto worker = [&] {
    std::size_t j = 0;
    try {
      std::vector<std::uint8_t> passed_row(points, 0U);
      for (;;) {
        j = next.fetch_add(1, std::memory_order_relaxed);
        if (j >= jobs || failed.load(std::memory_order_relaxed)) {
          break;
        }
        naming_out_of_memory(
            [&] {
              const std::size_t c = j % jobs_per_seed;
              return fmt::format("running seed {} of --seeds {} ({})", j / jobs_per_seed, o.seeds,
                                 c < o.configs.size() ? "configuration '" + o.configs[c].name + "'"
                                                      : std::string("the PI baseline"));
            },
            [&] { run_job(j, passed_row); });
        done.fetch_add(1, std::memory_order_relaxed);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!error) {
        error = std::current_exception();
      }
      failed = true;
    }
    const std::lock_guard<std::mutex> lock(mutex);
    finished.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back(worker);
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (done.load() < jobs && !failed.load()) {
      finished.wait_for(lock, std::chrono::milliseconds(200));
      if (progress) {
        lock.unlock();
        progress(done.load(), jobs);
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) {
    t.join();
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (error) {
    std::rethrow_exception(error);
  }

  for (const ConfigRuns& runs : result.configs) {
    result.steps += runs.steps;
  }
  if (result.pi) {
    result.steps += result.pi->steps;
  }
  return result;
}

}  // namespace qrecover::sim
