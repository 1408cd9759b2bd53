#include "options.hpp"

#include "qrecover_sim/route_drive.hpp"

#include "qrecover/config/presets.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/robot/turn_in_place.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace qrecover::sim::cli {

namespace {

std::string bound_text(double lo, double hi, bool lo_open, bool hi_open) {
  const auto show = [](double v) {
    return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : fmt::format("{}", v);
  };
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", show(lo), show(hi), hi_open ? ")" : "]");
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

CLI::Validator boolean_word() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::string word = text;
        std::transform(word.begin(), word.end(), word.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        for (const char* known : {"true", "false", "on", "off", "yes", "no", "1", "0"}) {
          if (word == known) {
            return std::string();
          }
        }
        return fmt::format("'{}' is not true or false (true/false, on/off, yes/no, 1/0)", text);
      },
      "BOOLEAN (true/false, on/off, yes/no, 1/0)");
}

void ScenarioFlags::add_to(CLI::App& app) {
  for_each_scenario_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    std::string help = f.help;
    if (*f.unit != '\0') {
      help += fmt::format(" ({})", f.unit);
    }
    if (f.before != nullptr) {
      help += fmt::format(" [default: {}]", scenario_field(f.before).name.flag);
    }
    CLI::Option* option = nullptr;
    if constexpr (std::is_same_v<T, bool>) {
      option = app.add_flag(f.name.flag, f.of(scenario_), help);
    } else if constexpr (std::is_same_v<T, std::size_t>) {
      option = app.add_option(f.name.flag, f.of(scenario_), help)
                   ->check(count_in(static_cast<std::uint64_t>(f.bounds.lo),
                                    static_cast<std::uint64_t>(f.bounds.hi)));
    } else {
      option = app.add_option(f.name.flag, f.of(scenario_), help)
                   ->check(number_in(f.bounds.lo, f.bounds.hi, f.bounds.lo_open, f.bounds.hi_open));
    }
    if (!std::is_same_v<T, bool> && f.before == nullptr) {
      option->capture_default_str();  // an after-change default is its before's, set by check()
    }
    option->group(f.damage ? "Damage" : "Robot and episode");
    options_[f.name.flag] = option;
  });
  options_.at("--latency-s")->excludes(options_.at("--latency-steps"));
  change_at_opt_ =
      app.add_option("--change-at-episode", change_at_,
                     "The damage changes after this many training episodes "
                     "(re-adaptation; needs " +
                         after_change_names([](const auto& n) { return n.flag; }) + ")")
          ->check(count_in(0, 1000000))
          ->group("Damage");
  add_route_flags(app);
}

void ScenarioFlags::add_route_flags(CLI::App& app) {
  route_opt_ =
      app.add_option("--route", scenario_.route,
                     fmt::format("The route driven: a name ({}) or a route file (docs/routes.md); "
                                 "a closed route is driven reset-free, an episode a lap",
                                 fmt::join(route_names, ", ")))
          ->capture_default_str()
          ->group("Robot and episode");
  laps_opt_ =
      app.add_option("--laps", scenario_.laps,
                     "Laps of a closed --route an evaluation drives (a training episode: one)")
          ->check(count_in(1, 1000))
          ->capture_default_str()
          ->group("Robot and episode");
}

void ScenarioFlags::check_route() {
  if (!scenario_.drives_route()) {
    if (laps_opt_->count() > 0 && scenario_.laps != 1) {
      throw CLI::ValidationError("--laps", "needs a closed --route (the line has no laps)");
    }
    return;
  }
  if (scenario_.shuttle) {
    throw CLI::ValidationError("--shuttle", "drives the line: not with --route " + scenario_.route);
  }
  std::optional<Route> route;
  try {
    route = io::load_route_or_named(scenario_.route);
  } catch (const Error& e) {
    throw CLI::ValidationError("--route", e.what());
  }
  if (!route->closed() && scenario_.laps != 1) {
    throw CLI::ValidationError("--laps",
                               fmt::format("needs a closed route; '{}' is open", scenario_.route));
  }
  // An episode is the route (a closed one's evaluation: its laps), judged over the last lap,
  // unless told otherwise.
  scenario_.route_closed = route->closed();
  const double laps = route->closed() ? static_cast<double>(scenario_.laps) : 1.0;
  if (options_.at("--episode-length")->count() == 0) {
    scenario_.episode_length_m = laps * route->length();
  }
  if (options_.at("--pass-window-m")->count() == 0) {
    scenario_.pass_window_m = route->length();
  }
}

void ScenarioFlags::check() {
  check_route();
  const auto given = [this](const auto& f) { return options_.at(f.name.flag)->count() > 0; };
  check_change(
      change_at_opt_->count() > 0, "--change-at-episode", given,
      [](const auto& n) { return n.flag; },
      [](const std::string& flag, const std::string& rule) {
        throw CLI::ValidationError(flag, rule);
      });
  if (change_at_opt_->count() > 0) {
    scenario_.change_at_episode = change_at_;
    complete_change(scenario_, given);
  }
  check_localization(scenario_, given, [](const std::string& flag, const std::string& rule) {
    throw CLI::ValidationError(flag, rule);
  });
  scenario_.latency_s = scenario_.latency();  // the JSON and the summary say the seconds
  const Bounds latency = scenario_field("latency_s").bounds;
  if (!latency.contains(scenario_.latency_s)) {
    throw CLI::ValidationError(
        "--latency-steps",
        fmt::format("{} periods of --period {} s are {} s, outside --latency-s's {}",
                    scenario_.latency_steps, scenario_.period_s, scenario_.latency_s,
                    latency.text()));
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

namespace {

template <class F>
using value_of = typename std::decay_t<F>::value_type;

/// A field's help on the command line: the table's text with unit, list rule and the schedule a
/// flag selects.
template <class F>
std::string flag_help(const F& f) {
  std::string help = f.help;
  if constexpr (std::is_same_v<value_of<F>, std::vector<double>>) {
    help += fmt::format(", comma list ({}{}, each in {})", f.unit,
                        f.order == ListOrder::increasing ? ", increasing"
                        : f.order == ListOrder::distinct ? ", all different"
                                                         : "",
                        f.bounds.text());
  } else if (*f.unit != '\0') {
    help += fmt::format(" ({})", f.unit);
  }
  if (const std::optional<RateKind> schedule = schedule_of(f.when)) {
    help += fmt::format(" (selects --rate {})", to_string(*schedule));
  }
  return help;
}

}  // namespace

void LearnerFlags::add_to(CLI::App& app) {
  const char* g = "Learner (overrides the named configuration)";
  for_each_learner_field([&](const auto& f) {
    using T = value_of<decltype(f)>;
    if (f.name.flag == nullptr) {
      return;  // speed: the scenario's --speed; recovery_enabled: --no-recovery below
    }
    Given& slot = given_[f.name.flag];
    std::string help = flag_help(f);
    if (f.default_from == Default::robot) {
      help += " [default: the simulated robot's]";  // not the named configuration's: apply()
    }
    if constexpr (std::is_same_v<T, double>) {
      slot.option =
          app.add_option(f.name.flag, f.of(values_), help)
              ->check(number_in(f.bounds.lo, f.bounds.hi, f.bounds.lo_open, f.bounds.hi_open));
    } else if constexpr (std::is_same_v<T, std::size_t>) {
      slot.option = app.add_option(f.name.flag, f.of(values_), help)
                        ->check(count_in(static_cast<std::uint64_t>(f.bounds.lo),
                                         static_cast<std::uint64_t>(f.bounds.hi)));
    } else if constexpr (std::is_same_v<T, bool>) {
      slot.option = app.add_option(f.name.flag, f.of(values_), help)->check(boolean_word());
    } else if constexpr (std::is_enum_v<T>) {
      slot.option =
          app.add_option(f.name.flag, slot.text, help)->check(CLI::IsMember(kind_names<T>()));
    } else {
      slot.option = app.add_option(f.name.flag, slot.text, help);
    }
    slot.option->group(g);
  });
  // The help text is set apart: as C++20, add_flag(name, "literal") is ambiguous in CLI11 2.1
  // (a char array is constructible from an integer there, so the flag-with-default overload fits).
  no_recovery_opt_ =
      app.add_flag("--no-recovery")->description("Turn the recovery guard off")->group(g);
}

void LearnerFlags::check() {
  std::vector<RateKind> schedules;  // of the given flags, for the rule below
  std::string schedule_flags;
  for_each_learner_field([&](const auto& f) {
    using T = value_of<decltype(f)>;
    if (f.name.flag == nullptr) {
      return;
    }
    if (const std::optional<RateKind> schedule = schedule_of(f.when)) {
      schedule_flags += fmt::format("{}{}", schedule_flags.empty() ? "" : ", ", f.name.flag);
      if (given(f.name.flag) &&
          std::find(schedules.begin(), schedules.end(), *schedule) == schedules.end()) {
        schedules.push_back(*schedule);
      }
    }
    if (!given(f.name.flag)) {
      return;
    }
    const std::string& text = given_.at(f.name.flag).text;
    if constexpr (std::is_enum_v<T>) {
      f.of(values_) = *parse_kind<T>(text);  // CLI11 checked the name
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      std::vector<double> values = number_list(text, f.name.flag, f.bounds.lo, f.bounds.hi,
                                               f.bounds.lo_open, f.bounds.hi_open);
      if (const std::optional<ListProblem> p = find_list_problem(values, f.bounds, f.order)) {
        throw CLI::ValidationError(
            f.name.flag, fmt::format("item {} ({}) {}", p->index + 1, values[p->index], p->rule));
      }
      f.of(values_) = std::move(values);
    }
  });
  if (!given("--rate") && schedules.size() > 1) {
    throw CLI::ValidationError("--alpha", fmt::format("flags of different learning-rate schedules "
                                                      "given together ({}); choose one with --rate",
                                                      schedule_flags));
  }
  if (no_recovery_opt_->count() > 0 && given("--recovery-steps")) {
    throw CLI::ValidationError("--no-recovery", "contradicts --recovery-steps");
  }
}

LearnerConfig LearnerFlags::apply(LearnerConfig c, const Scenario& scenario) const {
  std::optional<RateKind> selected;  // by a schedule's flag (check() allows one)
  for_each_learner_field([&](const auto& f) {
    if (f.name.flag != nullptr && given(f.name.flag)) {
      f.of(c) = f.of(values_);
      if (schedule_of(f.when)) {
        selected = schedule_of(f.when);
      }
    }
  });
  if (selected && !given("--rate")) {
    c.rate = *selected;
  }
  c.speed_m_s = scenario.speed_m_s;
  // A field whose default is the robot's, not given, is told what the simulated robot has.
  LearnerConfig simulated = c;
  simulated.latency_s = scenario.latency();
  simulated.set_acceleration(scenario.acceleration());
  for_each_learner_field([&](const auto& f) {
    if (f.default_from == Default::robot && !given(f.name.flag)) {
      f.of(c) = f.of(simulated);
    }
  });
  c.latency_told = true;  // --known-latency-s, or the simulated robot's
  if (no_recovery_opt_->count() > 0) {
    c.guard.enabled = false;
  }
  // Cross-field rules the named configuration and the flags must satisfy together.
  for (const FieldOrder& rule : learner_field_orders) {
    const double lower = learner_field_number(c, rule.lower);
    const double upper = learner_field_number(c, rule.upper);
    if (lower > upper) {
      const char* upper_flag = learner_field_names(rule.upper).flag;
      throw CLI::ValidationError(learner_field_names(rule.lower).flag,
                                 fmt::format("{} must be <= {} ({})", lower, upper_flag, upper));
    }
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
