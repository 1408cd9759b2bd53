// What an experiment's results say: the JSON document (scenario, configurations, metrics per
// configuration and for the PI baseline) and the console table.
#include "experiment.hpp"

#include "qrecover/config/learner_fields.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace qrecover::sim {

namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The summary of one metric over seeds (docs/metrics.md).
struct Distribution {
  std::size_t n = 0;
  double median = std::nan("");
  double mean = std::nan("");
  double p90 = std::nan("");
  stats::Interval ci95;
};

Distribution distribution_of(const std::vector<double>& v) {
  return {v.size(), stats::median(v), stats::mean(v), stats::quantile(v, 0.9), stats::mean_ci95(v)};
}

/// Quantiles and mean from the exact histogram; the mean's interval from the per-seed counts in
/// seed order (the order a vector of the values would have).
Distribution distribution_of(const stats::CountHistogram& h,
                             const std::vector<std::uint32_t>& by_seed) {
  const auto each = [&by_seed](const auto& f) {
    for (const std::uint32_t e : by_seed) {
      if (e != ConfigRuns::not_reached) {
        f(static_cast<double>(e));
      }
    }
  };
  return {static_cast<std::size_t>(h.size()), h.median(), h.mean(), h.quantile(0.9),
          stats::mean_ci95_of(each, static_cast<std::size_t>(h.size()))};
}

/// The per-seed counts that were reached, in seed order.
std::vector<double> reached(const std::vector<std::uint32_t>& by_seed) {
  std::vector<double> out;
  for (const std::uint32_t e : by_seed) {
    if (e != ConfigRuns::not_reached) {
      out.push_back(static_cast<double>(e));
    }
  }
  return out;
}

json distribution(const Distribution& d) {
  json j;
  j["n"] = d.n;
  j["median"] = number_or_null(d.median);
  j["mean"] = number_or_null(d.mean);
  j["p90"] = number_or_null(d.p90);
  j["ci95"] = json::array({number_or_null(d.ci95.lo), number_or_null(d.ci95.hi)});
  j["ci95_method"] = "normal approximation of the mean: mean +- 1.96 s / sqrt(n)";
  return j;
}

/// How far the robot left the path over the seeds (docs/metrics.md), in metres; max_run: the
/// run that went furthest (train --seed BASE --run I replays it).
json excursion(const std::vector<double>& per_seed) {
  json j = distribution(distribution_of(per_seed));
  const auto worst = std::max_element(per_seed.begin(), per_seed.end());
  j["max"] = per_seed.empty() ? json(nullptr) : json(*worst);
  j["max_run"] = per_seed.empty() ? json(nullptr) : json(worst - per_seed.begin());
  return j;
}

/// "205/234/255": median, p90 and max of per-seed metres, in millimetres, for the table.
/// median/p90/max over the seeds, times `scale`, with `digits` decimals.
std::string spread_text(const std::vector<double>& per_seed, double scale, int digits) {
  if (per_seed.empty()) {
    return "-";
  }
  return fmt::format("{:.{}f}/{:.{}f}/{:.{}f}", scale * stats::median(per_seed), digits,
                     scale * stats::quantile(per_seed, 0.9), digits,
                     scale * *std::max_element(per_seed.begin(), per_seed.end()), digits);
}

std::string excursion_mm(const std::vector<double>& per_seed) {
  return spread_text(per_seed, 1000.0, 0);
}

/// The corners' heading errors in degrees.
std::vector<double> heading_deg(const RouteRuns& r) {
  std::vector<double> deg;
  deg.reserve(r.corner_heading_rad.size());
  for (const double h : r.corner_heading_rad) {
    deg.push_back(rad_to_deg(h));
  }
  return deg;
}

double fraction(std::uint64_t k, std::uint64_t n) {
  return n > 0 ? static_cast<double>(k) / static_cast<double>(n) : std::nan("");
}

/// The detector's record (docs/metrics.md): its delay after the change, and false alarms.
json change_detection_json(const ConfigRuns& runs, bool change) {
  json j;
  j["detections_per_run"] = distribution(distribution_of(reached(runs.detections_by_seed)));
  j["false_alarm_fraction"] = fraction(runs.false_alarm_runs, runs.seeds());
  if (change) {
    const std::vector<double> episodes = reached(runs.detect_episodes_by_seed);
    json delay = distribution(distribution_of(episodes));
    delay["fraction"] = fraction(episodes.size(), runs.seeds());
    j["delay_episodes"] = delay;
    j["delay_steps"] = distribution(distribution_of(reached(runs.detect_steps_by_seed)));
  }
  return j;
}

json curves_json(const ConfigRuns& runs) {
  const std::size_t points = runs.training_episodes.size();
  const std::size_t seeds = runs.seeds();
  json pass_rate = json::array(), pass_lo = json::array(), pass_hi = json::array();
  json learned = json::array(), learned_lo = json::array(), learned_hi = json::array();
  json rms_median = json::array(), rms_q25 = json::array(), rms_q75 = json::array();
  std::vector<double> rms(seeds);
  std::uint64_t learned_by = 0;  // seeds whose first pass came after at most this many episodes
  std::size_t counted = 0;       // histogram values folded into learned_by
  for (std::size_t k = 0; k < points; ++k) {
    for (; counted <= runs.training_episodes[k]; ++counted) {
      learned_by += runs.episodes_to_learn.count(counted);
    }
    for (std::size_t i = 0; i < seeds; ++i) {
      rms[i] = runs.rms_m[i * points + k];
    }
    const stats::Interval p = stats::wilson_ci95(runs.passed[k], seeds);
    const stats::Interval l = stats::wilson_ci95(learned_by, seeds);
    pass_rate.push_back(fraction(runs.passed[k], seeds));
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
  j["training_episodes"] = runs.training_episodes;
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

}  // namespace

nlohmann::json scenario_json(const Scenario& s) {
  const Scenario defaults;
  json j;
  for_each_scenario_field([&](const auto& f) {
    const bool echoed = f.echo == Echo::always ||
                        (f.echo == Echo::when_set && f.of(s) != f.of(defaults)) ||
                        (f.echo == Echo::with_random_start && s.random_start) ||
                        (f.echo == Echo::with_change && s.change_at_episode) ||
                        (f.echo == Echo::with_localization && s.localized());
    if (f.name.json != nullptr && echoed) {
      j[f.name.json] = f.of(s);
    }
  });
  if (s.change_at_episode) {
    j["change_at_episode"] = *s.change_at_episode;
  }
  if (s.drives_route()) {  // the line's JSON stays as it was
    j["route"] = s.route;
    j["laps"] = s.laps;
  }
  j["max_steps"] = s.step_cap();  // the cap in force, not the flag's 0
  return j;
}

nlohmann::json config_json(const LearnerConfig& c) {
  // Every field with a JSON path while active, as table files write them (learner_meta): the
  // paths keep the block's layout ("epsilon": {"start": ...}, "alpha" a number or an object),
  // an inactive recovery guard is "recovery": false.
  json j = json::object();
  for_each_learner_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (f.name.json == nullptr) {
      return;  // recovery_enabled: "recovery" is false when it is off
    }
    const json::json_pointer at(std::string("/") + f.name.json);
    if (f.active(c)) {
      if constexpr (std::is_enum_v<T>) {
        j[at] = to_string(f.of(c));
      } else {
        j[at] = f.of(c);
      }
    } else if (f.off_when_inactive) {
      j[at] = false;
    }
  });
  return j;
}

namespace {
/// A route's metrics (docs/metrics.md).
json route_json(const RouteRuns& r) {
  return {{"away_from_corners_max_cross_track_m", excursion(r.away_from_corners_max_m)},
          {"corner_position_error_m", excursion(r.corner_position_m)},
          {"corner_heading_error_deg", excursion(heading_deg(r))}};
}
}  // namespace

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
  if (o.scenario.drives_route()) {
    j["unit"] = o.scenario.unit();  // a closed route's episode is a lap, an open one's the route
    j["protocol"]["unit"] = o.scenario.unit();
  }
  json configs = json::array();
  for (const ConfigRuns& runs : r.configs) {
    const Distribution episodes = distribution_of(runs.episodes_to_learn, runs.episodes_by_seed);
    json c;
    c["name"] = runs.config.name;
    c["config"] = config_json(runs.config);
    c["seeds"] = runs.seeds();
    c["learned_seeds"] = episodes.n;
    c["learned_fraction"] = fraction(episodes.n, runs.seeds());
    c["episodes_to_learn"] = distribution(episodes);
    c["forgot_fraction"] = number_or_null(fraction(runs.forgot, episodes.n));
    c["final_rms_cross_track_m"] = distribution(distribution_of(runs.final_rms_m));
    c["final_pass_fraction"] = fraction(runs.final_passed, runs.seeds());
    c["first_training_max_cross_track_m"] = excursion(runs.first_training_max_m);
    c["training_max_cross_track_m"] = excursion(runs.training_max_m);
    c["max_cross_track_m"] = excursion(runs.max_m);
    c["true_max_cross_track_m"] = excursion(runs.true_max_m);
    const Distribution true_episodes =
        distribution_of(runs.true_episodes_to_learn, runs.true_episodes_by_seed);
    c["true_learned_seeds"] = true_episodes.n;
    c["true_learned_fraction"] = fraction(true_episodes.n, runs.seeds());
    c["true_episodes_to_learn"] = distribution(true_episodes);
    c["final_true_rms_cross_track_m"] = distribution(distribution_of(runs.true_final_rms_m));
    if (!runs.route.empty()) {
      c["route"] = route_json(runs.route);
    }
    if (o.scenario.change_at_episode) {
      json readapt = distribution(distribution_of(runs.readapt_episodes, runs.readapt_by_seed));
      readapt["fraction"] = fraction(runs.readapt_episodes.size(), runs.seeds());
      c["readapt_episodes"] = readapt;
    }
    if (runs.config.adaptation.enabled()) {
      c["change_detection"] = change_detection_json(runs, o.scenario.change_at_episode.has_value());
    }
    c["steps"] = runs.steps;
    c["curves"] = curves_json(runs);
    configs.push_back(c);
  }
  j["configs"] = configs;
  if (r.pi) {
    j["pi_baseline"] = {
        {"gains", {{"kp", o.pi.kp}, {"ki", o.pi.ki}, {"limit_deg_s", o.pi.limit_deg_s}}},
        {"seeds", r.pi->final_rms_m.size()},
        {"final_rms_cross_track_m", distribution(distribution_of(r.pi->final_rms_m))},
        {"pass_fraction", fraction(r.pi->final_passed, r.pi->final_rms_m.size())},
        // A PI does not learn: its one run is its first, and all its training.
        {"first_training_max_cross_track_m", excursion(r.pi->max_m)},
        {"training_max_cross_track_m", excursion(r.pi->max_m)},
        {"true_max_cross_track_m", excursion(r.pi->true_max_m)},
        {"final_true_rms_cross_track_m", distribution(distribution_of(r.pi->true_final_rms_m))},
        {"true_pass_fraction", fraction(r.pi->true_final_passed, r.pi->final_rms_m.size())},
        {"steps", r.pi->steps}};
    if (!r.pi->route.empty()) {
      j["pi_baseline"]["route"] = route_json(r.pi->route);
    }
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

namespace {
/// On a route: each learner's and the PI's route metrics of the last evaluation.
void print_route_table(std::ostream& out, const ExperimentResult& r) {
  const auto row = [&out](const std::string& name, const RouteRuns& m) {
    if (m.empty()) {
      return;
    }
    fmt::print(out, "{:<14} {:>30} {:>22} {:>22}\n", name,
               spread_text(m.away_from_corners_max_m, 1000.0, 1),
               spread_text(m.corner_position_m, 1000.0, 1), spread_text(heading_deg(m), 1.0, 2));
  };
  if (r.configs.empty() || r.configs.front().route.empty()) {
    return;
  }
  fmt::print(out, "{:<14} {:>30} {:>22} {:>22}\n", "route", "away from corners max mm",
             "corner position mm", "corner heading deg");
  for (const ConfigRuns& runs : r.configs) {
    row(runs.config.name, runs.route);
  }
  if (r.pi) {
    row("PI baseline", r.pi->route);
  }
}
}  // namespace

void print_table(std::ostream& out, const ExperimentOptions& o, const ExperimentResult& r) {
  const Scenario& sc = o.scenario;
  fmt::print(out,
             "scenario: {}, speed {} m/s, period {} s, {:g} m {}{}{}; {} seeds, "
             "up to {} training {}, greedy evaluation every {}\n",
             sc.damage_summary(), sc.speed_m_s, sc.period_s, sc.episode_length_m, sc.unit(),
             sc.shuttle        ? ", shuttle (no reset)"
             : sc.random_start ? ", random start"
                               : ", start on the line",
             sc.change_at_episode
                 ? fmt::format(", bias {} deg/s, motor ratio {} after episode {}",
                               sc.bias_after_deg_s, sc.motor_ratio_after, *sc.change_at_episode)
                 : std::string(),
             o.seeds, o.max_episodes, sc.unit(), o.eval_every);
  fmt::print(out,
             "{:<14} {:>6} {:>8}  {:>22} {:>5} {:>7} {:>9} {:>8} {:>13} {:>13} {:>9} {:>9}{}\n",
             "config", "seeds", "learned", fmt::format("{}: mean [95% CI]", sc.unit()), "p90",
             "median", "forgot", "RMS mm", "1st-run mm", "training mm", "true lrn", "true RMS",
             sc.change_at_episode ? "  readapt median  detect steps" : "");
  const auto num = [](double v, int digits) {
    return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("-");
  };
  for (const ConfigRuns& runs : r.configs) {
    const Distribution e = distribution_of(runs.episodes_to_learn, runs.episodes_by_seed);
    const std::string mean_ci =
        fmt::format("{} [{}, {}]", num(e.mean, 2), num(e.ci95.lo, 2), num(e.ci95.hi, 2));
    const Distribution t = distribution_of(runs.true_episodes_to_learn, runs.true_episodes_by_seed);
    fmt::print(out,
               "{:<14} {:>6} {:>7.1f}%  {:>22} {:>5} {:>7} {:>8.1f}% {:>8} {:>13} {:>13} {:>8.1f}% "
               "{:>9}{}\n",
               runs.config.name, runs.seeds(), 100.0 * fraction(e.n, runs.seeds()), mean_ci,
               num(e.p90, 1), num(e.median, 1), e.n == 0 ? 0.0 : 100.0 * fraction(runs.forgot, e.n),
               num(1000.0 * stats::median(runs.final_rms_m), 2),
               excursion_mm(runs.first_training_max_m), excursion_mm(runs.training_max_m),
               100.0 * fraction(t.n, runs.seeds()),
               num(1000.0 * stats::median(runs.true_final_rms_m), 2),
               sc.change_at_episode
                   ? fmt::format("  {:>14} {:>13}", num(runs.readapt_episodes.median(), 1),
                                 num(stats::median(reached(runs.detect_steps_by_seed)), 0))
                   : std::string());
  }
  if (r.pi) {
    fmt::print(
        out, "{:<14} {:>6} {:>8}  {:>22} {:>5} {:>7} {:>9} {:>8} {:>13} {:>13} {:>9} {:>9}\n",
        "PI baseline", r.pi->final_rms_m.size(), "-", "-", "-", "-", "-",
        num(1000.0 * stats::median(r.pi->final_rms_m), 2), excursion_mm(r.pi->max_m),
        excursion_mm(r.pi->max_m), "-", num(1000.0 * stats::median(r.pi->true_final_rms_m), 2));
  }
  print_route_table(out, r);
  fmt::print(out,
             "{0}: training {0} to the first passing evaluation, over the seeds that "
             "learned; RMS: median final greedy RMS cross-track over the last {1:g} m;\n"
             "1st-run, training: the largest |cross-track| in the first training {2} and in "
             "all training, median/p90/max over the seeds (the PI: its one run);\n"
             "true lrn, true RMS (mm): the same evaluations judged on the true pose (what the "
             "robot did on the floor)\n",
             sc.unit(), sc.pass_window_m, sc.shuttle ? "leg" : "episode");
  fmt::print(out,
             "{} steps in {:.2f} s on {} threads: {:.2f} million steps/s ({:.2f} million per "
             "CPU-second)\n",
             r.steps, r.wall_seconds, r.threads,
             r.wall_seconds > 0.0 ? static_cast<double>(r.steps) / r.wall_seconds / 1e6 : 0.0,
             r.cpu_seconds > 0.0 ? static_cast<double>(r.steps) / r.cpu_seconds / 1e6 : 0.0);
}

}  // namespace qrecover::sim
