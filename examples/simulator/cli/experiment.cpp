#include "experiment.hpp"

#include "qrecover_sim/shuttle.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover/config/with_trainer.hpp"
#include "qrecover/training/session.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <mutex>
#include <thread>

namespace qrecover::sim {
namespace {

/// The protocol of one seed: max_episodes training episodes, a greedy evaluation after every
/// eval_every-th and after the last; the metrics come from the session. No allocation per step
/// or per episode.
template <class TrainerT, class Robot, class PathT>
void drive_learner(TrainerT& trainer, Robot& robot, const PathT& path, const ExperimentOptions& o,
                   RunOutcome& out, std::uint8_t* passed_row, double* rms_row) {
  SessionParams session;
  session.episodes = o.max_episodes;
  session.eval_every = o.eval_every;
  session.evaluate_last = true;
  session.damage_change_after = o.scenario.change_at_episode;
  session.reopen_at_change = o.reopen_at_change;
  std::size_t point = 0;
  EpisodeRecord record;
  const SessionResult r =
      run_session(trainer, robot, path, session, record, [&](const SessionEvent& event) {
        const EpisodeSummary& s = event.record.summary;
        out.steps += s.steps;
        if (event.role == EpisodeRole::scheduled_evaluation) {
          passed_row[point] = s.passed ? 1U : 0U;
          rms_row[point] = evaluation_rms_m(s);
          ++point;
        }
      });
  out.episodes_to_learn = r.episodes_to_learn;
  out.forgot = r.forgot();
  out.readapt_episodes = r.readapt_episodes;
  out.detections = r.detections;
  out.detections_before_change = r.detections_before_change;
  out.detect_episodes = r.detect_episodes;
  out.detect_steps = r.detect_steps;
  out.final_rms_m = r.final_rms_m();
  out.final_passed = r.final_passed();
}

struct Job {
  std::size_t config;  ///< == configs.size() for the PI baseline
  std::size_t seed;
};

}  // namespace

std::uint64_t experiment_result_bytes(const ExperimentOptions& o) noexcept {
  constexpr std::uint64_t max = ~std::uint64_t{0};
  const auto mul = [](std::uint64_t a, std::uint64_t b) {
    return a != 0 && b > max / a ? max : a * b;
  };
  const auto add = [](std::uint64_t a, std::uint64_t b) { return b > max - a ? max : a + b; };
  const std::uint64_t points = o.eval_every == 0 ? 0 : o.max_episodes / o.eval_every;
  const std::uint64_t per_run =
      add(sizeof(RunOutcome), mul(points, sizeof(std::uint8_t) + sizeof(double)));
  const std::uint64_t runs = mul(o.configs.size(), o.seeds);
  const std::uint64_t pi = o.run_pi ? mul(o.seeds, sizeof(double) + 1 + sizeof(std::uint64_t)) : 0;
  const std::uint64_t jobs = mul(add(o.configs.size(), 1), mul(o.seeds, sizeof(Job)));
  return add(add(mul(runs, per_run), pi), jobs);
}

ExperimentResult run_experiment(const ExperimentOptions& o, const ProgressFn& progress) {
  require_parameter(o.seeds >= 1, "--seeds", o.seeds, "must be >= 1");
  require_parameter(o.max_episodes >= 1, "--max-episodes", o.max_episodes, "must be >= 1");
  require_parameter(o.eval_every >= 1, "--eval-every", o.eval_every, "must be >= 1");
  // Up front, not gigabytes later: every run's outcome and curve stay in memory.
  if (const std::uint64_t bytes = experiment_result_bytes(o); bytes > experiment_max_result_bytes) {
    throw_invalid_parameter(
        "--seeds", o.seeds,
        fmt::format("{} runs ({} configurations) with {} evaluations each (--max-episodes {} / "
                    "--eval-every {}) keep {} MiB of results, more than {} MiB: use fewer seeds "
                    "or evaluations",
                    o.seeds * o.configs.size(), o.configs.size(), o.max_episodes / o.eval_every,
                    o.max_episodes, o.eval_every, bytes >> 20, experiment_max_result_bytes >> 20));
  }
  for (const LearnerConfig& c : o.configs) {
    c.validate();
  }
  // Fail before starting threads if the scenario is unusable.
  (void)o.scenario.sim_params(0);

  ExperimentResult result;
  const std::size_t points = o.max_episodes / o.eval_every;
  for (const LearnerConfig& c : o.configs) {
    ConfigRuns runs;
    runs.config = c;
    runs.runs.resize(o.seeds);
    for (std::size_t k = 1; k <= points; ++k) {
      runs.curves.training_episodes.push_back(k * o.eval_every);
    }
    runs.curves.passed.assign(o.seeds * points, 0U);
    runs.curves.rms_m.assign(o.seeds * points, 0.0);
    result.configs.push_back(std::move(runs));
  }
  if (o.run_pi) {
    PiRuns pi;
    pi.final_rms_m.assign(o.seeds, 0.0);
    pi.final_passed.assign(o.seeds, 0U);
    result.pi = std::move(pi);
  }
  std::vector<std::uint64_t> pi_steps(o.run_pi ? o.seeds : 0, 0);

  std::vector<Job> jobs;
  jobs.reserve((o.configs.size() + 1) * o.seeds);
  // Seed-major order keeps the configurations side by side in the progress.
  for (std::size_t i = 0; i < o.seeds; ++i) {
    for (std::size_t c = 0; c < o.configs.size(); ++c) {
      jobs.push_back({c, i});
    }
    if (o.run_pi) {
      jobs.push_back({o.configs.size(), i});
    }
  }

  const EpisodeSettings episode = o.scenario.episode_settings(false);
  PiEpisodeSettings pi_settings;
  pi_settings.speed_m_s = o.scenario.speed_m_s;
  pi_settings.period_s = o.scenario.period_s;
  pi_settings.episode_length_m = o.scenario.episode_length_m;
  pi_settings.max_steps = episode.max_steps;
  pi_settings.pass = episode.pass;
  if (!o.configs.empty()) {
    pi_settings.angle.lookahead_m = o.configs.front().lookahead_m;
  }

  const auto run_job = [&](const Job& job) {
    const std::uint64_t robot_seed = derive_seed(o.base_seed, job.seed, robot_stream);
    if (job.config == o.configs.size()) {
      // The PI baseline does not learn: one episode with the damage the learners end with.
      SimRobot robot(o.scenario.sim_params(robot_seed, /*final_damage=*/true));
      PiController pi(o.pi, o.scenario.period_s);
      const EpisodeSummary s = run_pi_episode(robot, Scenario::path(), pi, pi_settings);
      result.pi->final_rms_m[job.seed] = evaluation_rms_m(s);
      result.pi->final_passed[job.seed] = s.passed ? 1U : 0U;
      pi_steps[job.seed] = s.steps;
      return;
    }
    ConfigRuns& runs = result.configs[job.config];
    SimRobot robot(o.scenario.sim_params(robot_seed));
    const TrainerParams params =
        trainer_params(runs.config, episode, derive_seed(o.base_seed, job.seed, learner_stream));
    with_trainer(runs.config, params, [&](auto& trainer) {
      std::uint8_t* passed_row = runs.curves.passed.data() + job.seed * points;
      double* rms_row = runs.curves.rms_m.data() + job.seed * points;
      if (o.scenario.shuttle) {
        ShuttleRobot shuttle(robot, TurnInPlaceParams{});
        drive_learner(trainer, shuttle, shuttle.path(), o, runs.runs[job.seed], passed_row,
                      rms_row);
      } else {
        drive_learner(trainer, robot, Scenario::path(), o, runs.runs[job.seed], passed_row,
                      rms_row);
      }
    });
  };

  unsigned threads = o.threads > 0 ? o.threads : std::max(1U, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, jobs.size()));
  result.threads = threads;

  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;

  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const auto worker = [&] {
    for (;;) {
      const std::size_t j = next.fetch_add(1, std::memory_order_relaxed);
      if (j >= jobs.size() || failed.load(std::memory_order_relaxed)) {
        break;
      }
      try {
        run_job(jobs[j]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) {
          error = std::current_exception();
        }
        failed = true;
      }
      done.fetch_add(1, std::memory_order_relaxed);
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
    while (done.load() < jobs.size() && !failed.load()) {
      finished.wait_for(lock, std::chrono::milliseconds(200));
      if (progress) {
        lock.unlock();
        progress(done.load(), jobs.size());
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
    for (const RunOutcome& r : runs.runs) {
      result.steps += r.steps;
    }
  }
  if (result.pi) {
    for (const std::uint64_t s : pi_steps) {
      result.pi->steps += s;
    }
    result.steps += result.pi->steps;
  }
  return result;
}

// ---- summaries -----------------------------------------------------------------------------

namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json distribution(const std::vector<double>& v) {
  json j;
  j["n"] = v.size();
  j["median"] = number_or_null(stats::median(v));
  j["mean"] = number_or_null(stats::mean(v));
  j["p90"] = number_or_null(stats::quantile(v, 0.9));
  const stats::Interval ci = stats::mean_ci95(v);
  j["ci95"] = json::array({number_or_null(ci.lo), number_or_null(ci.hi)});
  j["ci95_method"] = "normal approximation of the mean: mean +- 1.96 s / sqrt(n)";
  return j;
}

struct ConfigSummary {
  std::size_t seeds = 0;
  std::vector<double> episodes_to_learn;
  std::size_t forgot = 0;
  std::vector<double> final_rms;
  std::size_t final_passed = 0;
  std::vector<double> readapt;
  std::vector<double> detect_episodes, detect_steps, detections;
  std::size_t false_alarm_runs = 0;
  std::uint64_t steps = 0;
};

ConfigSummary summarise(const ConfigRuns& runs) {
  ConfigSummary s;
  s.seeds = runs.runs.size();
  for (const RunOutcome& r : runs.runs) {
    if (r.episodes_to_learn) {
      s.episodes_to_learn.push_back(static_cast<double>(*r.episodes_to_learn));
      s.forgot += r.forgot ? 1U : 0U;
    }
    s.final_rms.push_back(r.final_rms_m);
    s.final_passed += r.final_passed ? 1U : 0U;
    if (r.readapt_episodes) {
      s.readapt.push_back(static_cast<double>(*r.readapt_episodes));
    }
    if (r.detect_episodes) {
      s.detect_episodes.push_back(static_cast<double>(*r.detect_episodes));
      s.detect_steps.push_back(static_cast<double>(*r.detect_steps));
    }
    s.detections.push_back(static_cast<double>(r.detections));
    s.false_alarm_runs += r.detections_before_change > 0 ? 1U : 0U;
    s.steps += r.steps;
  }
  return s;
}

double fraction(std::size_t k, std::size_t n) {
  return n > 0 ? static_cast<double>(k) / static_cast<double>(n) : std::nan("");
}

json curves_json(const ConfigRuns& runs) {
  const Curves& c = runs.curves;
  const std::size_t points = c.training_episodes.size();
  const std::size_t seeds = runs.runs.size();
  json pass_rate = json::array(), pass_lo = json::array(), pass_hi = json::array();
  json learned = json::array(), learned_lo = json::array(), learned_hi = json::array();
  json rms_median = json::array(), rms_q25 = json::array(), rms_q75 = json::array();
  std::vector<double> rms(seeds);
  for (std::size_t k = 0; k < points; ++k) {
    std::size_t passed = 0;
    std::size_t learned_by = 0;
    for (std::size_t i = 0; i < seeds; ++i) {
      passed += c.passed[i * points + k];
      rms[i] = c.rms_m[i * points + k];
      const auto& e = runs.runs[i].episodes_to_learn;
      learned_by += e && *e <= c.training_episodes[k] ? 1U : 0U;
    }
    const stats::Interval p = stats::wilson_ci95(passed, seeds);
    const stats::Interval l = stats::wilson_ci95(learned_by, seeds);
    pass_rate.push_back(fraction(passed, seeds));
    pass_lo.push_back(p.lo);
    pass_hi.push_back(p.hi);
    learned.push_back(fraction(learned_by, seeds));
    learned_lo.push_back(l.lo);
    learned_hi.push_back(l.hi);
    rms_median.push_back(stats::quantile(rms, 0.5));
    rms_q25.push_back(stats::quantile(rms, 0.25));
    rms_q75.push_back(stats::quantile(rms, 0.75));
  }
  json j;
  j["training_episodes"] = c.training_episodes;
  j["pass_rate"] = pass_rate;
  j["pass_rate_ci95_lo"] = pass_lo;
  j["pass_rate_ci95_hi"] = pass_hi;
  j["learned_fraction"] = learned;
  j["learned_fraction_ci95_lo"] = learned_lo;
  j["learned_fraction_ci95_hi"] = learned_hi;
  j["rms_cross_track_m_median"] = rms_median;
  j["rms_cross_track_m_q25"] = rms_q25;
  j["rms_cross_track_m_q75"] = rms_q75;
  j["ci_method"] = "pass and learned fractions: 95 % Wilson score interval; RMS: quartiles";
  return j;
}

/// The detector's record (docs/metrics.md): its delay after the change, and false alarms.
json change_detection_json(const ConfigSummary& s, bool change) {
  json j;
  j["detections_per_run"] = distribution(s.detections);
  j["false_alarm_fraction"] = fraction(s.false_alarm_runs, s.seeds);
  if (change) {
    json episodes = distribution(s.detect_episodes);
    episodes["fraction"] = fraction(s.detect_episodes.size(), s.seeds);
    j["delay_episodes"] = episodes;
    j["delay_steps"] = distribution(s.detect_steps);
  }
  return j;
}

}  // namespace

nlohmann::json scenario_json(const Scenario& s) {
  json j;
  j["bias_deg_s"] = s.bias_deg_s;
  j["motor_ratio"] = s.motor_ratio;
  j["wheel_radius_scale"] = s.wheel_radius_scale;
  j["odom_yaw_drift_deg_per_m"] = s.odom_yaw_drift_deg_per_m;
  j["latency_steps"] = s.latency_steps;
  j["latency_s"] = s.latency();
  j["turn_noise_deg_s"] = s.turn_noise_deg_s;
  j["pose_noise_m"] = s.pose_noise_m;
  j["magni_limits"] = s.magni_limits;
  j["speed_m_s"] = s.speed_m_s;
  j["period_s"] = s.period_s;
  j["episode_length_m"] = s.episode_length_m;
  j["random_start"] = s.random_start;
  if (s.shuttle) {
    j["shuttle"] = true;  // absent otherwise: the JSON of reset runs is unchanged
  }
  if (s.random_start) {
    j["start_y_max_m"] = s.start_y_max_m;
    j["start_yaw_max_deg"] = s.start_yaw_max_deg;
  }
  if (s.change_at_episode) {
    j["change_at_episode"] = *s.change_at_episode;
    j["bias_after_deg_s"] = s.bias_after_deg_s;
    j["motor_ratio_after"] = s.motor_ratio_after;
  }
  j["pass_tolerance_m"] = s.pass_tolerance_m;
  j["pass_window_m"] = s.pass_window_m;
  j["max_steps"] = s.step_cap();
  return j;
}

nlohmann::json config_json(const LearnerConfig& c) {
  json j;
  j["bin_edges_deg"] = c.bin_edges_deg;
  j["actions_deg_s"] = c.actions_deg_s;
  j["speed_m_s"] = c.speed_m_s;
  j["lookahead_m"] = c.lookahead_m;
  j["state"] = to_string(c.state);
  j["latency_s"] = c.latency_s;
  j["predict_state"] = c.predict_state;
  j["delay_reward"] = c.delay_reward;
  j["greedy_after_passes"] = c.greedy_after_passes;
  j["restore_best"] = c.restore_best;
  j["exploit_tried_only"] = c.exploit_tried_only;
  if (c.trim_gain > 0.0) {
    j["trim"] = {{"gain", c.trim_gain},
                 {"window_deg", c.trim_window_deg},
                 {"limit_deg_s", c.trim_limit_deg_s}};
  }
  j["change_signal"] = to_string(c.adaptation.signal);
  if (c.adaptation.enabled()) {
    j["change_window_steps"] = c.adaptation.window_steps;
    j["change_threshold"] = c.adaptation.threshold;
    j["reopen_keep_visits"] = c.adaptation.keep_visits;
    j["reopen_keep_values"] = c.adaptation.keep_values;
  }
  j["explorer"] = to_string(c.explorer);
  if (c.explorer == ExplorerKind::epsilon_greedy) {
    j["epsilon"] = {{"start", c.epsilon.start}, {"decay", c.epsilon.decay}, {"min", c.epsilon.min}};
  }
  if (c.explorer == ExplorerKind::count_bonus || c.explorer == ExplorerKind::directed) {
    j["count_bonus"] = c.count_bonus.bonus;
  }
  j["initial_value"] = c.initial_value;
  j["rate"] = to_string(c.rate);
  switch (c.rate) {
    case RateKind::constant:
      j["alpha"] = c.constant_rate.value;
      break;
    case RateKind::episode_decay:
      j["alpha"] = {{"start", c.decay_rate.start},
                    {"end", c.decay_rate.end},
                    {"step", c.decay_rate.decrement},
                    {"every_episodes", c.decay_rate.every_episodes}};
      break;
    case RateKind::visit_count:
      j["alpha"] = {{"omega", c.visit_rate.omega}, {"alpha_min", c.visit_rate.alpha_min}};
      break;
  }
  j["gamma"] = c.gamma;
  j["recovery"] = c.recovery_enabled ? json(c.recovery_steps) : json(false);
  j["reward"] = to_string(c.reward);
  if (c.reward == RewardKind::combined_angle) {
    j["reward_scale_deg"] = c.reward_scale_deg;
  }
  return j;
}

nlohmann::json to_json(const ExperimentOptions& o, const ExperimentResult& r) {
  json j;
  j["scenario"] = scenario_json(o.scenario);
  j["protocol"] = {{"seeds", o.seeds},
                   {"max_episodes", o.max_episodes},
                   {"eval_every", o.eval_every},
                   {"base_seed", o.base_seed}};
  if (o.scenario.shuttle) {
    j["unit"] = "legs";  // every count of episodes below counts shuttle legs
    j["protocol"]["unit"] = "legs";
  }
  json configs = json::array();
  for (const ConfigRuns& runs : r.configs) {
    const ConfigSummary s = summarise(runs);
    json c;
    c["name"] = runs.config.name;
    c["config"] = config_json(runs.config);
    c["seeds"] = s.seeds;
    c["learned_seeds"] = s.episodes_to_learn.size();
    c["learned_fraction"] = fraction(s.episodes_to_learn.size(), s.seeds);
    c["episodes_to_learn"] = distribution(s.episodes_to_learn);
    c["forgot_fraction"] = number_or_null(fraction(s.forgot, s.episodes_to_learn.size()));
    c["final_rms_cross_track_m"] = distribution(s.final_rms);
    c["final_pass_fraction"] = fraction(s.final_passed, s.seeds);
    if (o.scenario.change_at_episode) {
      json readapt = distribution(s.readapt);
      readapt["fraction"] = fraction(s.readapt.size(), s.seeds);
      c["readapt_episodes"] = readapt;
    }
    if (runs.config.adaptation.enabled()) {
      c["change_detection"] = change_detection_json(s, o.scenario.change_at_episode.has_value());
    }
    c["steps"] = s.steps;
    c["curves"] = curves_json(runs);
    configs.push_back(c);
  }
  j["configs"] = configs;
  if (r.pi) {
    j["pi_baseline"] = {
        {"gains", {{"kp", o.pi.kp}, {"ki", o.pi.ki}, {"limit_deg_s", o.pi.limit_deg_s}}},
        {"seeds", r.pi->final_rms_m.size()},
        {"final_rms_cross_track_m", distribution(r.pi->final_rms_m)},
        {"pass_fraction", fraction(static_cast<std::size_t>(std::count(
                                       r.pi->final_passed.begin(), r.pi->final_passed.end(), 1U)),
                                   r.pi->final_passed.size())},
        {"steps", r.pi->steps}};
  } else {
    j["pi_baseline"] = nullptr;
  }
  j["steps"] = r.steps;
  j["threads"] = r.threads;
  j["wall_seconds"] = r.wall_seconds;
  j["steps_per_second"] =
      number_or_null(r.wall_seconds > 0.0 ? static_cast<double>(r.steps) / r.wall_seconds : 0.0);
  j["cpu_seconds"] = r.cpu_seconds;
  j["steps_per_cpu_second"] =
      number_or_null(r.cpu_seconds > 0.0 ? static_cast<double>(r.steps) / r.cpu_seconds : 0.0);
  return j;
}

void print_table(std::ostream& out, const ExperimentOptions& o, const ExperimentResult& r) {
  const Scenario& sc = o.scenario;
  fmt::print(out,
             "scenario: bias {} deg/s{}, speed {} m/s, period {} s, {} m {}{}{}; {} seeds, "
             "up to {} training {}, greedy evaluation every {}\n",
             sc.bias_deg_s, sc.damage_summary(), sc.speed_m_s, sc.period_s, sc.episode_length_m,
             sc.unit(),
             sc.shuttle        ? ", shuttle (no reset)"
             : sc.random_start ? ", random start"
                               : ", start on the line",
             sc.change_at_episode
                 ? fmt::format(", bias {} deg/s, motor ratio {} after episode {}",
                               sc.bias_after_deg_s, sc.motor_ratio_after, *sc.change_at_episode)
                 : std::string(),
             o.seeds, o.max_episodes, sc.unit(), o.eval_every);
  fmt::print(out, "{:<14} {:>6} {:>8}  {:>22} {:>5} {:>7} {:>9} {:>8}{}\n", "config", "seeds",
             "learned", fmt::format("{}: mean [95% CI]", sc.unit()), "p90", "median", "forgot",
             "RMS mm", sc.change_at_episode ? "  readapt median  detect steps" : "");
  const auto num = [](double v, int digits) {
    return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("-");
  };
  for (const ConfigRuns& runs : r.configs) {
    const ConfigSummary s = summarise(runs);
    const stats::Interval ci = stats::mean_ci95(s.episodes_to_learn);
    const std::string mean_ci = fmt::format("{} [{}, {}]", num(stats::mean(s.episodes_to_learn), 2),
                                            num(ci.lo, 2), num(ci.hi, 2));
    fmt::print(
        out, "{:<14} {:>6} {:>7.1f}%  {:>22} {:>5} {:>7} {:>8.1f}% {:>8}{}\n", runs.config.name,
        s.seeds, 100.0 * fraction(s.episodes_to_learn.size(), s.seeds), mean_ci,
        num(stats::quantile(s.episodes_to_learn, 0.9), 1),
        num(stats::median(s.episodes_to_learn), 1),
        s.episodes_to_learn.empty() ? 0.0 : 100.0 * fraction(s.forgot, s.episodes_to_learn.size()),
        num(1000.0 * stats::median(s.final_rms), 2),
        sc.change_at_episode ? fmt::format("  {:>14} {:>13}", num(stats::median(s.readapt), 1),
                                           num(stats::median(s.detect_steps), 0))
                             : std::string());
  }
  if (r.pi) {
    fmt::print(out, "{:<14} {:>6} {:>8}  {:>22} {:>5} {:>7} {:>9} {:>8}\n", "PI baseline",
               r.pi->final_rms_m.size(), "-", "-", "-", "-", "-",
               num(1000.0 * stats::median(r.pi->final_rms_m), 2));
  }
  fmt::print(out,
             "{0}: training {0} to the first passing evaluation, over the seeds that "
             "learned; RMS: median final greedy RMS cross-track over the last {1} m\n",
             sc.unit(), sc.pass_window_m);
  fmt::print(out,
             "{} steps in {:.2f} s on {} threads: {:.2f} million steps/s ({:.2f} million per "
             "CPU-second)\n",
             r.steps, r.wall_seconds, r.threads,
             r.wall_seconds > 0.0 ? static_cast<double>(r.steps) / r.wall_seconds / 1e6 : 0.0,
             r.cpu_seconds > 0.0 ? static_cast<double>(r.steps) / r.cpu_seconds / 1e6 : 0.0);
}

}  // namespace qrecover::sim
