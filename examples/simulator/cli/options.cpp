#include "options.hpp"

#include "qrecover/config/presets.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/robot/turn_in_place.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

namespace qrecover::sim::cli {

namespace {

std::string bound_text(double lo, double hi, bool lo_open, bool hi_open) {
  const auto show = [](double v) {
    return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : fmt::format("{}", v);
  };
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", show(lo), show(hi), hi_open ? ")" : "]");
}

void require_increasing(const std::vector<double>& values, const char* flag) {
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (!(values[i] > values[i - 1])) {
      throw CLI::ValidationError(
          flag, fmt::format("values must be strictly increasing, but item {} ({}) follows {}",
                            i + 1, values[i], values[i - 1]));
    }
  }
}
}  // namespace

void require_output_file(const std::string& file, const char* flag, bool streams,
                         std::size_t probe_bytes) {
  namespace fs = std::filesystem;
  if (file.empty()) {
    throw CLI::ValidationError(flag, "needs a file name, not an empty one");
  }
  try {
    if (io::output_target(file, streams) != io::OutputTarget::file) {
      return;  // a stream: nothing to create
    }
    const fs::path p(file);
    std::error_code ec;
    const fs::path folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (!fs::is_directory(folder, ec)) {
      throw CLI::ValidationError(flag, fmt::format("the folder of '{}' does not exist", file));
    }
    io::probe_output(file, streams, probe_bytes);
  } catch (const io::FileError& e) {
    throw CLI::ValidationError(flag, e.what());
  }
}

void require_distinct_files(const std::vector<NamedFile>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    for (std::size_t j = i + 1; j < files.size(); ++j) {
      if (!files[i].file.empty() && !files[j].file.empty() &&
          io::same_file(files[i].file, files[j].file)) {
        throw CLI::ValidationError(
            files[j].flag,
            fmt::format("'{}' is the same file as {} '{}': one would destroy the other",
                        files[j].file, files[i].flag, files[i].file));
      }
    }
  }
}

LearnerConfig named_learner_or_throw(const std::string& name) {
  try {
    return presets::by_name(name);
  } catch (const InvalidParameter&) {
    throw CLI::ValidationError("--config", fmt::format("unknown configuration '{}' (known: {})",
                                                       name, presets::names_joined()));
  }
}

namespace {

/// What is wrong with `text` as a number in the range, or "" when nothing is.
std::string number_problem(const std::string& text, double lo, double hi, bool lo_open,
                           bool hi_open, double* value = nullptr) {
  double v = 0.0;
  const char* const end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec == std::errc::result_out_of_range) {
    return fmt::format("'{}' is out of the range of a double", text);
  }
  if (ec != std::errc() || ptr != end) {
    return fmt::format("'{}' is not a number", text);
  }
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    return fmt::format("value {} must be a finite number in {}", text,
                       bound_text(lo, hi, lo_open, hi_open));
  }
  if (value != nullptr) {
    *value = v;
  }
  return std::string();
}

/// A comma list of numbers: no empty item, no trailing comma, each item a number in the range.
std::vector<double> number_list(const std::string& text, const char* flag, double lo, double hi,
                                bool lo_open, bool hi_open) {
  if (text.empty()) {
    throw CLI::ValidationError(flag, "needs a comma list of numbers, not an empty one");
  }
  std::vector<double> values;
  std::size_t start = 0;
  for (std::size_t item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    const std::string word = text.substr(start, comma == std::string::npos ? comma : comma - start);
    if (word.empty()) {
      throw CLI::ValidationError(
          flag, fmt::format("item {} of '{}' is empty{}", item, text,
                            comma == std::string::npos ? " (a trailing comma)" : ""));
    }
    double value = 0.0;
    if (const std::string problem = number_problem(word, lo, hi, lo_open, hi_open, &value);
        !problem.empty()) {
      throw CLI::ValidationError(flag, fmt::format("item {}: {}", item, problem));
    }
    values.push_back(value);
    if (comma == std::string::npos) {
      return values;
    }
    start = comma + 1;
  }
}

void require_unique(const std::vector<double>& values, const char* flag) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) {
        throw CLI::ValidationError(
            flag, fmt::format("item {} ({}) repeats item {}: every value must differ", i + 1,
                              values[i], j + 1));
      }
    }
  }
}

}  // namespace

CLI::Validator number_in(double lo, double hi, bool lo_open, bool hi_open) {
  return CLI::Validator(
      [=](std::string& text) { return number_problem(text, lo, hi, lo_open, hi_open); },
      "NUMBER in " + bound_text(lo, hi, lo_open, hi_open));
}

CLI::Validator count_in(std::uint64_t lo, std::uint64_t hi) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || (text.size() > 1 && text[0] == '0')) {
          return fmt::format(
              "'{}' is not a whole number in plain decimal (digits only, no sign "
              "or leading zero)",
              text);
        }
        std::uint64_t v = 0;
        const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || v < lo || v > hi) {
          return fmt::format("value {} must be a whole number in [{}, {}]", text, lo, hi);
        }
        return std::string();
      },
      fmt::format("INTEGER in [{}, {}]", lo, hi));
}

void ScenarioFlags::add_to(CLI::App& app) {
  Scenario& s = scenario_;
  const char* damage = "Damage";
  const char* robot = "Robot and episode";
  app.add_option("--bias-deg-s", s.bias_deg_s,
                 "Constant turn-rate bias added to every command (deg/s; the seed's handicap)")
      ->check(number_in(-360, 360))
      ->capture_default_str()
      ->group(damage);
  app.add_option("--motor-ratio", s.motor_ratio,
                 "Right wheel turns at this ratio of its command (1 = healthy)")
      ->check(number_in(0, 10, true))
      ->capture_default_str()
      ->group(damage);
  app.add_option("--wheel-radius-scale", s.wheel_radius_scale,
                 "Right wheel's true radius / nominal (flat tyre; odometry does not see it)")
      ->check(number_in(0, 10, true))
      ->capture_default_str()
      ->group(damage);
  app.add_option("--odom-yaw-drift-deg-per-m", s.odom_yaw_drift_deg_per_m,
                 "Reported yaw drifts from the truth by this much per metre driven")
      ->check(number_in(-360, 360))
      ->capture_default_str()
      ->group(damage);
  auto* latency_steps = app.add_option("--latency-steps", s.latency_steps,
                                       "Commands act this many control periods late")
                            ->check(count_in(0, SimParams::max_latency_periods))
                            ->capture_default_str()
                            ->group(damage);
  app.add_option("--latency-s", s.latency_s,
                 "Commands act this many seconds late (any value: a command can change mid-period)")
      ->check(number_in(0, DamageParams::max_latency_s))
      ->capture_default_str()
      ->excludes(latency_steps)
      ->group(damage);
  app.add_option("--turn-noise-deg-s", s.turn_noise_deg_s,
                 "Standard deviation of Gaussian noise on the executed turn rate (deg/s)")
      ->check(number_in(0, 360))
      ->capture_default_str()
      ->group(damage);
  app.add_option("--pose-noise-m", s.pose_noise_m,
                 "Standard deviation of Gaussian noise on the reported x and y (m)")
      ->check(number_in(0, 10))
      ->capture_default_str()
      ->group(damage);
  change_at_opt_ = app.add_option("--change-at-episode", change_at_,
                                  "The damage changes after this many training episodes "
                                  "(re-adaptation; needs --bias-after-deg-s or "
                                  "--motor-ratio-after)")
                       ->check(count_in(0, 1000000))
                       ->group(damage);
  bias_after_opt_ = app.add_option("--bias-after-deg-s", s.bias_after_deg_s,
                                   "Turn-rate bias after --change-at-episode (deg/s) "
                                   "[default: --bias-deg-s]")
                        ->check(number_in(-360, 360))
                        ->group(damage);
  ratio_after_opt_ = app.add_option("--motor-ratio-after", s.motor_ratio_after,
                                    "Motor ratio after --change-at-episode [default: "
                                    "--motor-ratio]")
                         ->check(number_in(0, 10, true))
                         ->group(damage);

  app.add_flag("--magni-limits", s.magni_limits,
               "Acceleration limits of the Magni on (1.1 m/s^2, 5 rad/s^2)")
      ->group(robot);
  app.add_option("--speed", s.speed_m_s, "Forward speed (m/s)")
      ->check(number_in(0, 1, true))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--period", s.period_s, "Control period (s)")
      ->check(number_in(SimParams::min_period_s, 10))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--episode-length", s.episode_length_m, "Path length of an episode (m)")
      ->check(number_in(0, 1000, true))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--max-steps", s.max_steps,
                 "Decisions before an episode is cut (0: three times the nominal steps)")
      ->check(count_in(0, max_steps_per_episode))
      ->capture_default_str()
      ->group(robot);
  app.add_flag("--random-start", s.random_start,
               "Start each episode at a random offset and heading within the start bounds")
      ->group(robot);
  app.add_flag("--shuttle", s.shuttle,
               "Reset-free: after each leg (evaluations too) turn on the spot with the damage "
               "acting and drive the same line back; counts legs")
      ->group(robot);
  app.add_option("--start-y-max-m", s.start_y_max_m, "Random start: largest |offset| (m)")
      ->check(number_in(0, 10))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--start-yaw-max-deg", s.start_yaw_max_deg,
                 "Random start: largest |heading offset| (deg)")
      ->check(number_in(0, 180))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--pass-tolerance-m", s.pass_tolerance_m,
                 "An evaluation passes when |cross-track| stays below this over the window (m)")
      ->check(number_in(0, 10, true))
      ->capture_default_str()
      ->group(robot);
  app.add_option("--pass-window-m", s.pass_window_m,
                 "The pass window: the last this many metres of the episode")
      ->check(number_in(0, 1000, true))
      ->capture_default_str()
      ->group(robot);
}

void ScenarioFlags::check() {
  const bool after_given = bias_after_opt_->count() + ratio_after_opt_->count() > 0;
  if (change_at_opt_->count() > 0 && !after_given) {
    throw CLI::ValidationError("--change-at-episode",
                               "needs --bias-after-deg-s or --motor-ratio-after");
  }
  for (const CLI::Option* after : {bias_after_opt_, ratio_after_opt_}) {
    if (after->count() > 0 && change_at_opt_->count() == 0) {
      throw CLI::ValidationError(after->get_name(), "needs --change-at-episode");
    }
  }
  if (change_at_opt_->count() > 0) {
    scenario_.change_at_episode = change_at_;
    if (bias_after_opt_->count() == 0) {
      scenario_.bias_after_deg_s = scenario_.bias_deg_s;
    }
    if (ratio_after_opt_->count() == 0) {
      scenario_.motor_ratio_after = scenario_.motor_ratio;
    }
  }
  // An episode of more decisions than --max-steps may allow would run for hours (--period 1e-9).
  const double nominal_steps =
      std::ceil(scenario_.episode_length_m / (scenario_.speed_m_s * scenario_.period_s));
  if (nominal_steps > static_cast<double>(max_steps_per_episode)) {
    throw CLI::ValidationError(
        "--period", fmt::format("{} s makes an episode {} control steps (--episode-length {} m / "
                                "(--speed {} m/s x --period)), more than {}",
                                scenario_.period_s, nominal_steps, scenario_.episode_length_m,
                                scenario_.speed_m_s, max_steps_per_episode));
  }
  // The shuttle's turn predicts through the latency with a fixed command history.
  const std::size_t latency_periods =
      LatencySplit::of(scenario_.latency(), scenario_.period_s).periods;
  if (scenario_.shuttle && latency_periods > TurnInPlace<>::max_latency_periods) {
    throw CLI::ValidationError(
        "--shuttle", fmt::format("the turn on the spot covers at most {} control periods of "
                                 "latency; {} s is {} periods of --period {} s",
                                 TurnInPlace<>::max_latency_periods, scenario_.latency(),
                                 latency_periods, scenario_.period_s));
  }
  if (scenario_.pass_window_m > scenario_.episode_length_m) {
    throw CLI::ValidationError(
        "--pass-window-m", fmt::format("{} m is longer than the episode (--episode-length {} m)",
                                       scenario_.pass_window_m, scenario_.episode_length_m));
  }
}

void LearnerFlags::add_to(CLI::App& app) {
  const char* g = "Learner (overrides the named configuration)";
  bins_opt_ = app.add_option("--bin-edges-deg", bin_edges_text_,
                             "Combined-angle bin edges, comma list (deg, increasing, each in "
                             "(-180, 180)); n edges make n + 1 states [default "
                             "-20,-15,-10,-5,0,5,10,15,20]")
                  ->group(g);
  actions_opt_ = app.add_option("--actions-deg-s", actions_text_,
                                "Turn rates to choose from, comma list (deg/s, all different, each "
                                "in [-1000, 1000]) [default -50,-25,-15,-5,0,5,15,25,50]")
                     ->group(g);
  lookahead_opt_ = app.add_option("--lookahead", lookahead_,
                                  "Look-ahead distance of the combined angle (m) [default 0.5]")
                       ->check(number_in(0, 100, true))
                       ->group(g);
  state_opt_ = app.add_option("--state", state_,
                              "angle: the combined-angle bin (the seed's); angle-previous-action: "
                              "the bin crossed with the action commanded before")
                   ->check(CLI::IsMember(kind_names<StateKind>()))
                   ->group(g);
  known_latency_opt_ =
      app.add_option("--known-latency-s", known_latency_,
                     "The latency the learner is told (s), as a step test on the robot would "
                     "measure it [default: the simulated latency]")
          ->check(number_in(0, 10))
          ->group(g);
  predict_state_opt_ =
      app.add_option("--predict-state", predict_state_,
                     "true: bin the angle of the pose predicted through the commands in flight "
                     "(nominal kinematics)")
          ->group(g);
  delay_reward_opt_ = app.add_option("--delay-reward", delay_reward_,
                                     "true: reward a decision with the measurement taken once its "
                                     "command has acted")
                          ->group(g);
  greedy_after_opt_ =
      app.add_option("--greedy-after-passes", greedy_after_,
                     "After this many passing evaluations in a row, train greedily until one "
                     "fails (0: always explore)")
          ->check(count_in(0, 1000000))
          ->group(g);
  restore_best_opt_ = app.add_option("--restore-best", restore_best_,
                                     "true: when an evaluation fails, go back once to the table "
                                     "of the best passing evaluation")
                          ->group(g);
  tried_only_opt_ = app.add_option("--exploit-tried-only", tried_only_,
                                   "true: greedy choices pick among the actions already tried "
                                   "in the state")
                        ->group(g);
  count_bonus_opt_ =
      app.add_option("--count-bonus", count_bonus_,
                     "Count-bonus and directed explorers: the bonus (count-bonus: Q + "
                     "bonus / sqrt(1 + updates))")
          ->check(number_in(0, 1000))
          ->group(g);
  initial_value_opt_ = app.add_option("--initial-value", initial_value_,
                                      "Every Q value before learning (0: optimistic, the "
                                      "rewards are <= 0)")
                           ->check(number_in(-1000, 1000))
                           ->group(g);
  trim_gain_opt_ = app.add_option("--trim-gain", trim_gain_,
                                  "Learned trim added to every turn rate: it moves by this many "
                                  "deg/s per second per metre of cross-track near the line (0: "
                                  "no trim)")
                       ->check(number_in(0, 100000))
                       ->group(g);
  trim_window_opt_ =
      app.add_option("--trim-window-deg", trim_window_,
                     "The trim moves only while |combined angle| is below this (deg)")
          ->check(number_in(0, 180, true))
          ->group(g);
  trim_limit_opt_ =
      app.add_option("--trim-limit-deg-s", trim_limit_, "The trim stays within +- this (deg/s)")
          ->check(number_in(0, 1000))
          ->group(g);
  change_signal_opt_ =
      app.add_option("--detect-change", change_signal_,
                     "Re-adaptation: what the damage-change detector watches (td-error: |TD "
                     "error| of learnt steps; tracking: |cross-track|; off)")
          ->check(CLI::IsMember(kind_names<ChangeSignal>()))
          ->group(g);
  change_window_opt_ = app.add_option("--change-window-steps", change_window_,
                                      "Re-adaptation: learnt steps in the detector's window")
                           ->check(count_in(1, max_change_window_steps))
                           ->group(g);
  change_threshold_opt_ =
      app.add_option("--change-threshold", change_threshold_,
                     "Re-adaptation: a change when the window mean exceeds this times the "
                     "lowest window mean since learning (re-)started")
          ->check(number_in(1, 1e6, true))
          ->group(g);
  keep_visits_opt_ = app.add_option("--reopen-keep-visits", keep_visits_,
                                    "Re-adaptation: on a detected change every visit count is "
                                    "scaled by this (0: forgotten, 1: kept, exploring resumes)")
                         ->check(number_in(0, 1))
                         ->group(g);
  keep_values_opt_ = app.add_option("--reopen-keep-values", keep_values_,
                                    "Re-adaptation: on a detected change every value moves toward "
                                    "the initial value, keeping this fraction of the difference")
                         ->check(number_in(0, 1))
                         ->group(g);
  explorer_opt_ = app.add_option("--explorer", explorer_, "Exploration while training")
                      ->check(CLI::IsMember(kind_names<ExplorerKind>()))
                      ->group(g);
  rate_opt_ = app.add_option("--rate", rate_,
                             "Learning-rate schedule (the alpha flags below pick one by "
                             "themselves)")
                  ->check(CLI::IsMember(kind_names<RateKind>()))
                  ->group(g);
  alpha_opt_ = app.add_option("--alpha", alpha_, "Constant learning rate (selects --rate constant)")
                   ->check(number_in(0, 1, true))
                   ->group(g);
  alpha_start_opt_ = app.add_option("--alpha-start", alpha_start_,
                                    "Episode decay: first alpha (selects --rate episode-decay)")
                         ->check(number_in(0, 1, true))
                         ->group(g);
  alpha_end_opt_ = app.add_option("--alpha-end", alpha_end_, "Episode decay: lowest alpha")
                       ->check(number_in(0, 1, true))
                       ->group(g);
  alpha_step_opt_ = app.add_option("--alpha-step", alpha_step_,
                                   "Episode decay: alpha drops by this much per step")
                        ->check(number_in(0, 1))
                        ->group(g);
  alpha_every_opt_ = app.add_option("--alpha-every", alpha_every_,
                                    "Episode decay: one step every this many training episodes")
                         ->check(count_in(1, 1000000))
                         ->group(g);
  omega_opt_ = app.add_option("--omega", omega_,
                              "Visit-count rate: alpha = 1 / (1 + n)^omega (selects --rate "
                              "visit-count)")
                   ->check(number_in(0, 1, true))
                   ->group(g);
  alpha_min_opt_ = app.add_option("--alpha-min", alpha_min_, "Visit-count rate: lowest alpha")
                       ->check(number_in(0, 1))
                       ->group(g);
  gamma_opt_ =
      app.add_option("--gamma", gamma_, "Discount factor")->check(number_in(0, 1))->group(g);
  recovery_opt_ = app.add_option("--recovery-steps", recovery_steps_,
                                 "Recovery guard: steer back after this many consecutive steps "
                                 "in an extreme bin [default 3]")
                      ->check(count_in(0, 1000000))
                      ->group(g);
  // The help text is set apart: as C++20, add_flag(name, "literal") is ambiguous in CLI11 2.1
  // (a char array is constructible from an integer there, so the flag-with-default overload fits).
  no_recovery_opt_ =
      app.add_flag("--no-recovery")->description("Turn the recovery guard off")->group(g);
  eps_start_opt_ = app.add_option("--epsilon-start", eps_start_,
                                  "Epsilon-greedy: epsilon = max(min, start * decay^episode)")
                       ->check(number_in(0, 1))
                       ->group(g);
  eps_decay_opt_ = app.add_option("--epsilon-decay", eps_decay_, "Epsilon-greedy: decay")
                       ->check(number_in(0, 1, true))
                       ->group(g);
  eps_min_opt_ = app.add_option("--epsilon-min", eps_min_, "Epsilon-greedy: floor")
                     ->check(number_in(0, 1))
                     ->group(g);
  reward_opt_ = app.add_option("--reward", reward_,
                               "centred-bin: -|centre - new bin| (the seed's); combined-angle: "
                               "-|angle| / --reward-scale-deg")
                    ->check(CLI::IsMember(kind_names<RewardKind>()))
                    ->group(g);
  reward_scale_opt_ =
      app.add_option("--reward-scale-deg", reward_scale_, "Combined-angle reward scale (deg)")
          ->check(number_in(0, 180, true))
          ->group(g);
}

void LearnerFlags::check() {
  if (bins_opt_->count() > 0) {
    bin_edges_deg_ = number_list(bin_edges_text_, "--bin-edges-deg", -180, 180, true, true);
    require_increasing(bin_edges_deg_, "--bin-edges-deg");
  }
  if (actions_opt_->count() > 0) {
    actions_deg_s_ = number_list(actions_text_, "--actions-deg-s", -1000, 1000, false, false);
    require_unique(actions_deg_s_, "--actions-deg-s");
  }
  const bool constant = alpha_opt_->count() > 0;
  const bool decay = alpha_start_opt_->count() + alpha_end_opt_->count() +
                         alpha_step_opt_->count() + alpha_every_opt_->count() >
                     0;
  const bool visits = omega_opt_->count() + alpha_min_opt_->count() > 0;
  if (rate_opt_->count() == 0 && int{constant} + int{decay} + int{visits} > 1) {
    throw CLI::ValidationError("--alpha",
                               "flags of different learning-rate schedules given together "
                               "(--alpha / --alpha-start,-end,-step,-every / --omega, "
                               "--alpha-min); choose one with --rate");
  }
  if (no_recovery_opt_->count() > 0 && recovery_opt_->count() > 0) {
    throw CLI::ValidationError("--no-recovery", "contradicts --recovery-steps");
  }
}

LearnerConfig LearnerFlags::apply(LearnerConfig c, const Scenario& scenario) const {
  c.speed_m_s = scenario.speed_m_s;
  if (bins_opt_->count() > 0) {
    c.bin_edges_deg = bin_edges_deg_;
  }
  if (actions_opt_->count() > 0) {
    c.actions_deg_s = actions_deg_s_;
  }
  if (lookahead_opt_->count() > 0) {
    c.lookahead_m = lookahead_;
  }
  if (state_opt_->count() > 0) {
    c.state = *parse_kind<StateKind>(state_);  // CLI11 checked the name
  }
  if (explorer_opt_->count() > 0) {
    c.explorer = *parse_kind<ExplorerKind>(explorer_);
  }
  if (alpha_opt_->count() > 0) {
    c.constant_rate.value = alpha_;
    c.rate = RateKind::constant;
  }
  const auto set_if = [](const CLI::Option* opt, auto& field, const auto& value) {
    if (opt->count() > 0) {
      field = value;
    }
  };
  set_if(alpha_start_opt_, c.decay_rate.start, alpha_start_);
  set_if(alpha_end_opt_, c.decay_rate.end, alpha_end_);
  set_if(alpha_step_opt_, c.decay_rate.decrement, alpha_step_);
  set_if(alpha_every_opt_, c.decay_rate.every_episodes, alpha_every_);
  if (alpha_start_opt_->count() + alpha_end_opt_->count() + alpha_step_opt_->count() +
          alpha_every_opt_->count() >
      0) {
    c.rate = RateKind::episode_decay;
  }
  set_if(omega_opt_, c.visit_rate.omega, omega_);
  set_if(alpha_min_opt_, c.visit_rate.alpha_min, alpha_min_);
  if (omega_opt_->count() + alpha_min_opt_->count() > 0) {
    c.rate = RateKind::visit_count;
  }
  if (rate_opt_->count() > 0) {
    c.rate = *parse_kind<RateKind>(rate_);
  }
  set_if(gamma_opt_, c.gamma, gamma_);
  set_if(recovery_opt_, c.recovery_steps, recovery_steps_);
  if (no_recovery_opt_->count() > 0) {
    c.recovery_enabled = false;
  }
  set_if(eps_start_opt_, c.epsilon.start, eps_start_);
  set_if(eps_decay_opt_, c.epsilon.decay, eps_decay_);
  set_if(eps_min_opt_, c.epsilon.min, eps_min_);
  if (reward_opt_->count() > 0) {
    c.reward = *parse_kind<RewardKind>(reward_);
  }
  set_if(reward_scale_opt_, c.reward_scale_deg, reward_scale_);
  c.latency_s = known_latency_opt_->count() > 0 ? known_latency_ : scenario.latency();
  set_if(predict_state_opt_, c.predict_state, predict_state_);
  set_if(delay_reward_opt_, c.delay_reward, delay_reward_);
  set_if(greedy_after_opt_, c.greedy_after_passes, greedy_after_);
  set_if(restore_best_opt_, c.restore_best, restore_best_);
  set_if(tried_only_opt_, c.exploit_tried_only, tried_only_);
  set_if(count_bonus_opt_, c.count_bonus.bonus, count_bonus_);
  set_if(initial_value_opt_, c.initial_value, initial_value_);
  set_if(trim_gain_opt_, c.trim_gain, trim_gain_);
  set_if(trim_window_opt_, c.trim_window_deg, trim_window_);
  set_if(trim_limit_opt_, c.trim_limit_deg_s, trim_limit_);
  if (change_signal_opt_->count() > 0) {
    c.adaptation.signal = *parse_kind<ChangeSignal>(change_signal_);
  }
  set_if(change_window_opt_, c.adaptation.window_steps, change_window_);
  set_if(change_threshold_opt_, c.adaptation.threshold, change_threshold_);
  set_if(keep_visits_opt_, c.adaptation.keep_visits, keep_visits_);
  set_if(keep_values_opt_, c.adaptation.keep_values, keep_values_);
  // Cross-field rules the named configuration and the flags must satisfy together.
  if (c.decay_rate.end > c.decay_rate.start) {
    throw CLI::ValidationError("--alpha-end", fmt::format("{} must be <= --alpha-start ({})",
                                                          c.decay_rate.end, c.decay_rate.start));
  }
  if (c.epsilon.min > c.epsilon.start) {
    throw CLI::ValidationError("--epsilon-min", fmt::format("{} must be <= --epsilon-start ({})",
                                                            c.epsilon.min, c.epsilon.start));
  }
  c.validate();
  return c;
}

void PiFlags::add_to(CLI::App& app) {
  const char* g = "PI baseline";
  app.add_option("--pi-kp", gains_.kp, "PI baseline: proportional gain on the combined angle (1/s)")
      ->check(number_in(0, 1000))
      ->capture_default_str()
      ->group(g);
  app.add_option("--pi-ki", gains_.ki, "PI baseline: integral gain (1/s^2)")
      ->check(number_in(0, 1000))
      ->capture_default_str()
      ->group(g);
  app.add_option("--pi-limit-deg-s", gains_.limit_deg_s, "PI baseline: turn-rate limit (deg/s)")
      ->check(number_in(0, 1000, true))
      ->capture_default_str()
      ->group(g);
}

}  // namespace qrecover::sim::cli
