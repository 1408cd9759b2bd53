#include "learner_params.hpp"

#include "qrecover_magni/magni_defaults.hpp"
#include "qrecover_magni/ros_params.hpp"

#include <qrecover/config/presets.hpp>
#include <qrecover/io/atomic_file.hpp>
#include <qrecover/io/learner_file.hpp>
#include <qrecover/io/route_file.hpp>
#include <qrecover/io/table_lock.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>

namespace qrecover::magni {
namespace {

namespace fs = std::filesystem;

/// Bytes to probe the CSV's folder with: its size is not known before the end.
constexpr std::size_t csv_probe_bytes = std::size_t{64} << 10;

/// The library's rule for an output (io::output_target, io::probe_output), applied before the
/// robot moves, not after the first episode: a regular file or a new name (with `streams`, also
/// /dev/null and this process's standard output or error); a device, FIFO or folder is refused,
/// and so is a folder that cannot take a test file of `bytes`. Missing folders are created (a
/// fresh ~/.ros). Errors name the parameter and its value.
void require_output(const ros::NodeHandle& pnh, const std::string& name, const std::string& file,
                    bool streams, std::size_t bytes) {
  if (file.empty()) {
    return;
  }
  try {
    if (io::output_target(file, streams) != io::OutputTarget::file) {
      return;  // a stream: nothing to create or probe
    }
    const fs::path target(file);
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) {
      magni::throw_bad_param(
          pnh, name, file,
          fmt::format("cannot create its folder {}: {}", folder.string(), ec.message()));
    }
    io::probe_output(file, streams, bytes);
  } catch (const io::FileError& e) {
    magni::throw_bad_param(pnh, name, file, e.cause());
  }
}

/// Two outputs, or the table read and an output, that are one file would destroy each other.
/// `other_what` names the other file ("parameter /node/qtable_path").
void require_distinct(const ros::NodeHandle& pnh, const std::string& name, const std::string& file,
                      const std::string& other_what, const std::string& other) {
  if (!file.empty() && !other.empty() && io::same_file(file, other)) {
    magni::throw_bad_param(
        pnh, name, file,
        fmt::format("is the same file as {} = {}: one would destroy the other", other_what, other));
  }
}

/// The values of each learning-rate schedule (the table's fields of a schedule): given while
/// ~rate selects another schedule, they would do nothing, so they are refused, naming both
/// parameters. (qrecover-sim's flags select their schedule instead: a command line is one
/// run, a parameter server keeps values from earlier launches.)
void require_active_schedule(const ros::NodeHandle& pnh, RateKind rate) {
  for_each_learner_field([&](const auto& f) {
    const std::optional<RateKind> owner = schedule_of(f.when);
    if (owner && *owner != rate && pnh.hasParam(f.name.param)) {
      magni::throw_bad_param(
          pnh, f.name.param, magni::detail::describe(pnh, f.name.param),
          fmt::format("sets the {} schedule, but {} is {} (set it to {} too)", to_string(*owner),
                      pnh.resolveName("rate"), to_string(rate), to_string(*owner)));
    }
  });
}

/// `value` of ~name must not exceed ~other's.
void require_at_most(const ros::NodeHandle& pnh, const std::string& name, double value,
                     const std::string& other, double other_value) {
  if (value > other_value) {
    magni::throw_bad_param(pnh, name, fmt::format("{}", value),
                           fmt::format("must be <= {} ({})", pnh.resolveName(other), other_value));
  }
}

/// What a configuration that handles latency assumes of the robot, for each field whose default
/// is the robot's (Default::robot) and that is not set: the Magni's (magni_defaults.hpp). Told
/// limits the base lacks cost little in the simulator, not told limits it has a lot.
LearnerConfig assumed_magni(LearnerConfig c) {
  c.latency_s = magni::default_latency_s;
  c.set_acceleration(magni::default_acceleration());
  return c;
}

/// The named configuration (~config) with every learner field overridden by its parameter
/// (qrecover/config/learner_fields.hpp: the names, ranges and kinds qrecover-sim's flags have;
/// --alpha-start is ~alpha_start, --known-latency-s is ~latency_s).
LearnerConfig read_learner_config(const ros::NodeHandle& pnh) {
  LearnerConfig c = presets::by_name(magni::choice_param(pnh, "config", "best", presets::names()));
  c.speed_m_s = LearnerConfig{}.speed_m_s;  // ~speed is the robot's, not the named config's
  for_each_learner_field([&](const auto& f) {
    if (f.name.param != nullptr) {  // a field the node sets in its own way has no parameter
      f.of(c) = magni::field_param(pnh, f, f.of(c));
    }
  });
  require_active_schedule(pnh, c.rate);
  for (const FieldOrder& rule : learner_field_orders) {
    require_at_most(pnh, learner_field_names(rule.lower).param, learner_field_number(c, rule.lower),
                    learner_field_names(rule.upper).param, learner_field_number(c, rule.upper));
  }
  // Latency and limits: measure them first (qrecover_latency_probe); run_node bounds the latency
  // by the period. Unset under a configuration that handles latency, a guess is better than none.
  if (c.predict_state || c.delay_reward) {
    const LearnerConfig assumed = assumed_magni(c);
    for_each_learner_field([&](const auto& f) {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(f)>::value_type, double>) {
        if (f.default_from == Default::robot && !pnh.hasParam(f.name.param)) {
          f.of(c) = f.of(assumed);
          if (f.active(c)) {
            ROS_WARN(
                "qrecover: %s is not set: assuming %s, the Magni's; set this robot's "
                "(qrecover_latency_probe measures the latency and the turn-rate limit: "
                "docs/magni.md)",
                pnh.resolveName(f.name.param).c_str(),
                fmt::format("{:.4g} {}", f.of(c), f.unit).c_str());
          }
        }
      }
    });
  }
  c.latency_told = true;  // ~latency_s, or the Magni's above
  c.validate();
  return c;
}

}  // namespace

NodeParams read_params(const ros::NodeHandle& pnh) {
  NodeParams p;
  p.config = read_learner_config(pnh);
  const LearnerConfig& c = p.config;

  p.episode.episode_length_m = magni::positive_param(pnh, "episode_length_m", 4.0, 1000.0);
  p.episode.max_steps = magni::count_param(pnh, "max_steps", 300, 1, 100000);
  p.route_name = magni::param_or<std::string>(pnh, "route", "");
  p.path_topic = magni::param_or<std::string>(pnh, "path_topic", "");
  if (!p.route_name.empty() && !p.path_topic.empty()) {
    magni::throw_bad_param(pnh, "path_topic", p.path_topic,
                           fmt::format("and {} = {} are two routes: give one",
                                       pnh.resolveName("route"), p.route_name));
  }
  if (!p.route_name.empty()) {
    try {
      p.route = io::load_route_or_named(p.route_name);
    } catch (const Error& e) {
      magni::throw_bad_param(pnh, "route", p.route_name, e.what());
    }
  }
  p.path_corner_radius_m = magni::number_param(pnh, "path_corner_radius_m", 100.0, 0.0, 100.0);
  p.laps = magni::count_param(pnh, "laps", 1, 1, 1000);
  p.episode.pass.window_m =
      magni::positive_param(pnh, "pass_window_m", p.episode.pass.window_m, 1000.0);
  p.episode.pass.tolerance_m =
      magni::positive_param(pnh, "pass_tolerance_m", p.episode.pass.tolerance_m, 10.0);
  p.episode.record_steps = true;  // the trajectory topic and CSV need every step
  p.seed = static_cast<std::uint64_t>(magni::count_param(pnh, "seed", 0, 0, 2147483647));
  p.mode = magni::kind_param(pnh, "mode", EpisodeMode::train);
  p.episodes = magni::count_param(pnh, "episodes", 30, 1, 1000000);
  p.eval_every = magni::count_param(pnh, "eval_every", 2, 0, 1000000);
  p.stop_when_passed = magni::param_or<bool>(pnh, "stop_when_passed", false);
  p.qtable_path = magni::param_or<std::string>(pnh, "qtable_path", "");
  p.force_new = magni::param_or<bool>(pnh, "force_new", false);
  p.use_other_speed = magni::param_or<bool>(pnh, "use_other_speed", false);
  p.trajectory_csv = magni::param_or<std::string>(pnh, "trajectory_csv", "");
  if (p.mode == EpisodeMode::evaluate && p.qtable_path.empty()) {
    ROS_WARN("qrecover: ~mode evaluate without ~qtable_path evaluates an empty table");
  }
  if (!p.qtable_path.empty()) {
    // Before the robot moves, not after: a table that could not be saved or loaded.
    if (const std::optional<std::string> problem = io::learner_file_problem(p.config)) {
      magni::throw_bad_param(pnh, "qtable_path", p.qtable_path, *problem);
    }
  }
  const std::string table_param = "parameter " + pnh.resolveName("qtable_path");
  require_distinct(pnh, "trajectory_csv", p.trajectory_csv, table_param, p.qtable_path);
  if (p.force_new && !p.qtable_path.empty()) {  // the backup is kept in either mode
    require_distinct(pnh, "trajectory_csv", p.trajectory_csv,
                     "~force_new's backup of " + table_param,
                     io::next_backup_name(p.qtable_path).string());
  }
  if (p.mode == EpisodeMode::train && !p.qtable_path.empty()) {  // evaluate only reads the table
    require_distinct(pnh, "trajectory_csv", p.trajectory_csv, "the lock file of " + table_param,
                     io::lock_file_for(p.qtable_path).string());
    require_output(pnh, "qtable_path", p.qtable_path, false,
                   4096 + 46 * c.state_count() * c.action_count());
  }
  require_output(pnh, "trajectory_csv", p.trajectory_csv, true, csv_probe_bytes);
  return p;
}

void require_route_resets(const NodeParams& p, const ros::NodeHandle& pnh, bool shuttle) {
  if (shuttle && (p.route || !p.path_topic.empty())) {
    const std::string source = !p.path_topic.empty() ? "path_topic" : "route";
    magni::throw_bad_param(
        pnh, "episode_reset", "shuttle",
        fmt::format("drives the line back and forth: not with {}", pnh.resolveName(source)));
  }
}

void fit_episode(NodeParams& p, const ros::NodeHandle& pnh, double control_period_s,
                 const Route* route) {
  p.episode.control_period_s = control_period_s;
  if (route == nullptr) {
    if (pnh.hasParam("laps") && p.laps != 1) {
      magni::throw_bad_param(pnh, "laps", fmt::format("{}", p.laps),
                             "needs a closed route (~route or ~path_topic)");
    }
  } else {
    const std::string source = !p.path_topic.empty() ? "path_topic" : "route";
    if (!route->closed() && p.laps != 1) {
      magni::throw_bad_param(
          pnh, "laps", fmt::format("{}", p.laps),
          fmt::format("needs a closed route; {} is open", pnh.resolveName(source)));
    }
    const double laps = route->closed() ? static_cast<double>(p.laps) : 1.0;
    if (!pnh.hasParam("episode_length_m")) {
      p.episode.episode_length_m = laps * route->length();
    }
    if (!pnh.hasParam("pass_window_m")) {
      p.episode.pass.window_m = route->length();
    }
  }
  if (!pnh.hasParam("max_steps")) {
    p.episode.max_steps =
        default_step_cap(p.episode.episode_length_m, p.config.speed_m_s, control_period_s);
  }
}

}  // namespace qrecover::magni
