// qrecover_magni_node: learns, by tabular Q-learning, to drive a straight line on a Magni (or
// the fake Magni), with any named learner configuration of the simulator.
//
// Publishes /qrecover/episode (std_msgs/String, one JSON object per episode),
// /qrecover/target_path and /qrecover/trajectory (nav_msgs/Path), /qrecover/markers
// (visualization_msgs/MarkerArray: combined angle, state, action). Parameters: docs/magni.md.
#include "qrecover_magni/magni_robot_io.hpp"
#include "qrecover_magni/node_main.hpp"
#include "qrecover_magni/ros_conversions.hpp"
#include "qrecover_magni/ros_params.hpp"

#include <qrecover/config/presets.hpp>
#include <qrecover/config/with_trainer.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/atomic_file.hpp>
#include <qrecover/io/learner_file.hpp>
#include <qrecover/io/learner_store.hpp>
#include <qrecover/io/table_lock.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover/training/statistics.hpp>
#include <qrecover/training/trajectory_csv.hpp>

#include <fmt/format.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using namespace qrecover;
using magni::MagniRobotIO;
namespace fs = std::filesystem;

void on_signal(int /*sig*/) { MagniRobotIO::request_stop(); }

struct NodeParams {
  LearnerConfig config;
  EpisodeSettings episode;
  std::uint64_t seed = 0;
  EpisodeMode mode = EpisodeMode::train;
  std::size_t episodes = 30;  ///< training episodes (train) or evaluations (evaluate)
  std::size_t eval_every = 2;
  bool stop_when_passed = false;
  std::string qtable_path;
  bool force_new = false;  ///< keep an existing ~qtable_path file as FILE.bak and start fresh
  std::string trajectory_csv;
};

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

/// The latency assumed, by a configuration that handles latency, when ~latency_s is not given:
/// the simulator's realistic Magni's. Too long a guess costs little there, too short a lot
/// (docs/magni.md, "Then: learn with best").
constexpr double assumed_latency_s = 0.2;
/// The acceleration limits a predicting configuration assumes, each when not given: the
/// Magni's controller's (magni_bringup's default_robot.yaml: 1.1 m/s^2, 5 rad/s^2). Told limits
/// the base lacks cost little in the simulator, not told limits it has a lot (docs/magni.md).
constexpr double assumed_linear_accel_m_s2 = 1.1;
constexpr double assumed_angular_accel_deg_s2 = rad_to_deg(5.0);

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
  // Latency: measure it first (qrecover_latency_probe); run_node bounds it by the period.
  // Unset under a configuration that handles latency, a guess is better than none.
  if ((c.predict_state || c.delay_reward) && !pnh.hasParam("latency_s")) {
    c.latency_s = assumed_latency_s;
    ROS_WARN(
        "qrecover: %s is not set: assuming %.1f s; measure this robot's with "
        "qrecover_latency_probe (docs/magni.md) and set it",
        pnh.resolveName("latency_s").c_str(), assumed_latency_s);
  }
  // Each limit not given, a predicting configuration assumes the Magni controller's: the probe
  // measures only the turn rate's.
  if (c.predict_state) {
    const auto assume = [&pnh](const char* name, double& value, double assumed, const char* unit) {
      if (!pnh.hasParam(name)) {
        value = assumed;
        ROS_INFO("qrecover: %s is not set: assuming the Magni controller's %.1f %s (0: no limit)",
                 pnh.resolveName(name).c_str(), assumed, unit);
      }
    };
    assume("linear_accel_m_s2", c.linear_accel_m_s2, assumed_linear_accel_m_s2, "m/s^2");
    assume("angular_accel_deg_s2", c.angular_accel_deg_s2, assumed_angular_accel_deg_s2, "deg/s^2");
  }
  c.validate();
  return c;
}

NodeParams read_params(const ros::NodeHandle& pnh) {
  NodeParams p;
  p.config = read_learner_config(pnh);
  const LearnerConfig& c = p.config;

  p.episode.episode_length_m = magni::positive_param(pnh, "episode_length_m", 4.0, 1000.0);
  p.episode.max_steps = magni::count_param(pnh, "max_steps", 300, 1, 100000);
  p.episode.pass.window_m =
      magni::positive_param(pnh, "pass_window_m", p.episode.pass.window_m, 1000.0);
  p.episode.pass.tolerance_m =
      magni::positive_param(pnh, "pass_tolerance_m", p.episode.pass.tolerance_m, 10.0);
  p.episode.record_steps = true;  // the trajectory topic and CSV need every step
  p.seed = static_cast<std::uint64_t>(magni::count_param(pnh, "seed", 0, 0, 2147483647));
  p.mode = magni::choice_param(pnh, "mode", "train", {"train", "evaluate"}) == "train"
               ? EpisodeMode::train
               : EpisodeMode::evaluate;
  p.episodes = magni::count_param(pnh, "episodes", 30, 1, 1000000);
  p.eval_every = magni::count_param(pnh, "eval_every", 2, 0, 1000000);
  p.stop_when_passed = magni::param_or<bool>(pnh, "stop_when_passed", false);
  p.qtable_path = magni::param_or<std::string>(pnh, "qtable_path", "");
  p.force_new = magni::param_or<bool>(pnh, "force_new", false);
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
  if (p.mode == EpisodeMode::train && !p.qtable_path.empty()) {  // evaluate only reads the table
    require_distinct(pnh, "trajectory_csv", p.trajectory_csv, "the lock file of " + table_param,
                     io::lock_file_for(p.qtable_path).string());
    require_output(pnh, "qtable_path", p.qtable_path, false,
                   4096 + 46 * c.state_count() * c.action_count());
  }
  require_output(pnh, "trajectory_csv", p.trajectory_csv, true, csv_probe_bytes);
  return p;
}

geometry_msgs::PoseStamped pose_stamped(const Pose2D& p, const std::string& frame) {
  geometry_msgs::PoseStamped s;
  s.header.frame_id = frame;
  s.pose.position.x = p.x;
  s.pose.position.y = p.y;
  s.pose.orientation = magni::yaw_quaternion(p.yaw);
  return s;
}

/// The line of the current episode, which begin_episode may move (shuttle, operator).
struct CurrentPath {
  const MagniRobotIO* io;
  PathError project(const Pose2D& pose) const noexcept { return io->path().project(pose); }
  static constexpr double length() noexcept { return std::numeric_limits<double>::infinity(); }
};

/// The topics that show what the learner does.
class Telemetry {
public:
  Telemetry(ros::NodeHandle& nh, std::string frame, double episode_length_m)
      : frame_(std::move(frame)), episode_length_m_(episode_length_m) {
    episode_pub_ = nh.advertise<std_msgs::String>("qrecover/episode", 100, true);
    target_pub_ = nh.advertise<nav_msgs::Path>("qrecover/target_path", 1, true);
    trajectory_pub_ = nh.advertise<nav_msgs::Path>("qrecover/trajectory", 5, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("qrecover/markers", 10);
  }

  void begin(const StraightLine& line) {
    nav_msgs::Path target;
    target.header.frame_id = frame_;
    target.header.stamp = ros::Time::now();
    const Point2D o = line.origin();
    const double h = line.heading();
    const double length = episode_length_m_ + 0.5;
    for (const double s : {-0.5, length}) {
      target.poses.push_back(
          pose_stamped({o.x + s * std::cos(h), o.y + s * std::sin(h), h}, frame_));
    }
    target_pub_.publish(target);
    trajectory_.poses.clear();
    trajectory_.header.frame_id = frame_;
  }

  void step(const Pose2D& pose, double combined_angle, std::size_t state, std::size_t action,
            const VelocityCommand& cmd) {
    trajectory_.poses.push_back(pose_stamped(pose, frame_));
    if (trajectory_.poses.size() % 10 == 1) {
      trajectory_.header.stamp = ros::Time::now();
      trajectory_pub_.publish(trajectory_);
    }
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker arrow;
    arrow.header.frame_id = frame_;
    arrow.header.stamp = ros::Time::now();
    arrow.ns = "qrecover";
    arrow.id = 0;
    arrow.type = visualization_msgs::Marker::ARROW;
    arrow.action = visualization_msgs::Marker::ADD;
    arrow.pose = pose_stamped({pose.x, pose.y, pose.yaw + combined_angle}, frame_).pose;
    arrow.scale.x = 0.5;
    arrow.scale.y = 0.03;
    arrow.scale.z = 0.03;
    arrow.color.r = 1.0F;
    arrow.color.g = 0.6F;
    arrow.color.a = 1.0F;
    markers.markers.push_back(arrow);
    visualization_msgs::Marker text = arrow;
    text.id = 1;
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.pose = pose_stamped({pose.x, pose.y, 0.0}, frame_).pose;
    text.pose.position.z = 0.5;
    text.scale.x = text.scale.y = 0.0;
    text.scale.z = 0.12;
    text.color.r = text.color.g = text.color.b = 1.0F;
    text.text = fmt::format("angle {:+.1f} deg  state {}  action {} ({:+.0f} deg/s)",
                            rad_to_deg(combined_angle), state, action, rad_to_deg(cmd.angular));
    markers.markers.push_back(text);
    marker_pub_.publish(markers);
  }

  void end(const EpisodeRecord& record, const std::string& json) {
    trajectory_.poses.clear();
    for (const StepRecord& s : record.steps) {
      trajectory_.poses.push_back(pose_stamped(s.pose, frame_));
    }
    trajectory_.header.stamp = ros::Time::now();
    trajectory_pub_.publish(trajectory_);
    std_msgs::String msg;
    msg.data = json;
    episode_pub_.publish(msg);
  }

private:
  std::string frame_;
  double episode_length_m_;
  ros::Publisher episode_pub_;
  ros::Publisher target_pub_;
  ros::Publisher trajectory_pub_;
  ros::Publisher marker_pub_;
  nav_msgs::Path trajectory_;
};

/// Metres the robot drove in an episode that began at `start`, up to and including step `upto`:
/// with ~change_after_m of the fake Magni this tells when a detection came after the change.
double driven_m(const Pose2D& start, const std::vector<StepRecord>& steps,
                std::size_t upto = std::numeric_limits<std::size_t>::max()) {
  double d = 0.0;
  Point2D last{start.x, start.y};
  // By the trainer's step numbers: steps lost to a gap in the poses are not recorded.
  for (std::size_t i = 0; i < steps.size() && steps[i].step <= upto; ++i) {
    const Point2D p{steps[i].pose.x, steps[i].pose.y};
    d += std::hypot(p.x - last.x, p.y - last.y);
    last = p;
  }
  return d;
}

/// The detector's report of an episode, for its JSON and its log lines.
struct EpisodeDetection {
  std::size_t count = 0;
  std::optional<std::size_t> step;
  double driven_m = 0.0;  ///< by this node when the first one came
};

std::string episode_json(const EpisodeSummary& s, std::size_t training_episodes, bool learned,
                         const std::string& config, double driven_total_m,
                         const EpisodeDetection& detection) {
  nlohmann::json j = {{"episode", s.index},
                      {"mode", to_string(s.mode)},
                      {"learned", learned},
                      {"passed", s.passed},
                      {"training_episodes", training_episodes},
                      {"config", config},
                      {"end", to_string(s.end)},
                      {"steps", s.steps},
                      {"learned_steps", s.learned_steps},
                      {"guarded_steps", s.guarded_steps},
                      {"stale_ticks", s.stale_ticks},
                      {"progress_m", s.progress_m},
                      {"rms_cross_track_m", s.rms_cross_track_m},
                      {"window_max_abs_cross_track_m", s.window_max_abs_cross_track_m},
                      {"total_reward", s.total_reward},
                      {"driven_m", driven_total_m},
                      {"change_detections", detection.count}};
  if (detection.step) {
    j["change_detected_at_step"] = *detection.step;
    j["change_detected_driven_m"] = detection.driven_m;
  }
  return j.dump();
}

/// The one line a person reads per episode; the JSON topic carries the rest.
std::string episode_line(const EpisodeSummary& s, std::size_t training_episodes,
                         const std::optional<std::size_t>& learned_after,
                         const EpisodeDetection& detection) {
  const long rms_mm = std::lround(1e3 * evaluation_rms_m(s));
  if (s.mode == EpisodeMode::train) {
    return fmt::format(
        "training episode {} ({} in the table): {} after {} steps, {:.2f} m, RMS {} mm{}", s.index,
        training_episodes, to_string(s.end), s.steps, s.progress_m, rms_mm,
        detection.step ? fmt::format(", damage change detected at step {}", *detection.step)
                       : std::string());
  }
  const std::string learned =
      learned_after ? fmt::format("learned after {} training episodes", *learned_after)
                    : std::string("not learned yet");
  return fmt::format("evaluation {} {}: {}, RMS {} mm{}", s.index, s.passed ? "passed" : "failed",
                     learned, rms_mm,
                     s.end == EpisodeEnd::terminated ? "" : fmt::format(" ({})", to_string(s.end)));
}

void report_latency(const MagniRobotIO& io) {
  const auto& a = io.pose_to_command_s();
  const auto& b = io.tick_to_command_s();
  if (a.empty() || b.empty()) {
    ROS_INFO("qrecover: no motion command was sent, so there is no latency to report");
    return;
  }
  const std::string line = fmt::format(
      "qrecover latency over {} commands: pose arrival -> cmd_vel p50 {:.3f} ms p99 {:.3f} ms; "
      "tick -> cmd_vel p50 {:.3f} ms p99 {:.3f} ms",
      a.size(), 1e3 * stats::quantile(a, 0.5), 1e3 * stats::quantile(a, 0.99),
      1e3 * stats::quantile(b, 0.5), 1e3 * stats::quantile(b, 0.99));
  ROS_INFO("%s", line.c_str());
  std::printf("%s\n", line.c_str());
}

/// An episode that never began (the reset failed or the node is shutting down): not reported.
bool began(const EpisodeSummary& s) {
  return !(s.end == EpisodeEnd::aborted && s.steps == 0 && s.stale_ticks == 0);
}

template <class TrainerT>
int learn(TrainerT& trainer, const NodeParams& p, MagniRobotIO& io, Telemetry& telemetry,
          std::optional<io::LearnerStore>& store) {
  if (store) {
    const io::StoreStart start = store->start(trainer);
    if (start.backup) {
      ROS_WARN("qrecover: ~force_new: kept the old table as %s; starting empty",
               start.backup->string().c_str());
    }
    if (start.restored) {
      ROS_INFO("qrecover: resumed from %s (%zu training episodes)", p.qtable_path.c_str(),
               start.restored->training_episodes);
      for (const std::string& note : start.restored->notes) {
        ROS_WARN("qrecover: %s", note.c_str());
      }
    } else if (!p.force_new) {
      ROS_INFO("qrecover: no table at %s yet; starting empty", p.qtable_path.c_str());
    }
  }
  const CurrentPath path{&io};
  std::string csv(trajectory_csv_header);
  // A regular file is replaced whole after each episode; a stream (this process's standard
  // output or error) is given only the rows it has not had yet, and /dev/null nothing.
  const bool csv_is_file = !p.trajectory_csv.empty() &&
                           io::output_target(p.trajectory_csv, true) == io::OutputTarget::file;
  bool learned = false;
  std::size_t done = 0;  ///< every episode that began, the last one perhaps cut short
  bool cut_short = false;
  double driven_total_m = 0.0;  ///< by this node, in every episode

  const auto on_step = [&](const StepEvent& e) {
    if (e.step == 0) {
      telemetry.begin(io.path());
    }
    telemetry.step(e.observation.pose, e.observation.combined_angle, e.state.state, e.action,
                   e.command);
  };
  const auto on_episode = [&](const SessionEvent& event) {
    const EpisodeRecord& record = event.record;
    const EpisodeSummary& s = record.summary;
    if (!began(s)) {
      return MagniRobotIO::ok();  // retried while the node runs
    }
    ++done;
    cut_short = s.end == EpisodeEnd::aborted && s.abort_reason == AbortReason::shutdown;
    if (s.mode == EpisodeMode::evaluate) {
      learned = s.passed;
    }
    EpisodeDetection detection;
    detection.count = event.session.episode_detections;
    if (event.session.episode_detection) {
      detection.step = event.session.episode_detection->step;
      detection.driven_m = driven_total_m + driven_m(s.start_pose, record.steps, *detection.step);
    }
    driven_total_m += driven_m(s.start_pose, record.steps);
    const std::string json = episode_json(s, trainer.training_episodes(), learned, p.config.name,
                                          driven_total_m, detection);
    telemetry.end(record, json);
    if (const std::optional<std::string> line = detection_line(event.session)) {
      // On the robot nobody tells the node when the damage changed: where it noticed, and how
      // far it had driven (the fake Magni logs the distance of its change).
      ROS_WARN("qrecover: %s; %.2f m driven by this node", line->c_str(), detection.driven_m);
    }
    ROS_INFO("qrecover: %s", episode_line(s, trainer.training_episodes(),
                                          event.session.episodes_to_learn, detection)
                                 .c_str());
    if (!p.trajectory_csv.empty()) {
      append_trajectory_csv(csv, record, io.params().control_period_s);
      io::write_output_file(p.trajectory_csv, csv);
      if (!csv_is_file) {
        csv.clear();
      }
    }
    if (store) {
      store->save(trainer);  // evaluations too: the trim moves in them (learner_store.hpp)
    }
    return MagniRobotIO::ok();
  };

  SessionParams session;
  session.episodes = p.episodes;
  session.evaluate_only = p.mode == EpisodeMode::evaluate;
  session.eval_every = p.eval_every;
  session.stop_after_passes = p.stop_when_passed ? 1 : 0;
  session.retries_after_refusal = std::numeric_limits<std::size_t>::max();
  EpisodeRecord record;
  const SessionResult result = run_session(trainer, io, path, session, record, on_episode, on_step);
  const std::string episodes_run =
      fmt::format("{} episodes ({} training, {} evaluations{})", done, result.training_episodes,
                  result.evaluations, cut_short ? ", and one cut short" : "");

  io.stop_and_flush();
  report_latency(io);
  if (const std::optional<std::string> fault = io.fault()) {
    ROS_ERROR("qrecover: %s; stopped after %s", fault->c_str(), episodes_run.c_str());
    return 3;
  }
  if (!MagniRobotIO::stop_requested() && !ros::ok()) {
    // Not asked by a signal: roscpp was told to shut down, most often by the master because
    // another node registered under this name (roscpp's "Reason given" line above says).
    // rosconsole is down with roscpp, hence stderr.
    std::fprintf(stderr,
                 "qrecover_magni_node: roscpp shut this node down from outside (another node "
                 "started as %s?); stopped after %s\n",
                 ros::this_node::getName().c_str(), episodes_run.c_str());
    return 4;
  }
  if (MagniRobotIO::stop_requested()) {
    ROS_INFO("qrecover: stopped on request after %s", episodes_run.c_str());
  } else {
    ROS_INFO("qrecover: done after %s", episodes_run.c_str());
  }
  return 0;
}

int run_node() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  NodeParams p = read_params(pnh);
  // One trainer per table, held until the node exits: a second learner on the same file stops
  // here, before it moves the robot, naming the holder's pid. Evaluating only reads the file.
  std::optional<io::LearnerStore> store;
  if (!p.qtable_path.empty()) {
    const io::StoreUse use =
        p.mode == EpisodeMode::train ? io::StoreUse::train : io::StoreUse::evaluate;
    store = io::LearnerStore::open(p.qtable_path, p.config, {use, p.force_new});
    for (const fs::path& stale : store->removed_temporaries()) {
      ROS_INFO("qrecover: removed %s: a temporary file left by a save that was killed",
               stale.string().c_str());
    }
  }
  magni::MagniIOParams io_params = magni::MagniIOParams::from_ros(pnh);
  io_params.shuttle_latency_s = p.config.latency_s;  // the shuttle's turn predicts through it
  p.episode.control_period_s = io_params.control_period_s;
  if (LatencySplit::of(p.config.latency_s, io_params.control_period_s).periods >
      TrainerParams::max_predicted_periods) {
    magni::throw_bad_param(
        pnh, "latency_s", fmt::format("{}", p.config.latency_s),
        fmt::format("must be under {} whole control periods ({} {} s)",
                    TrainerParams::max_predicted_periods + 1, pnh.resolveName("control_period_s"),
                    io_params.control_period_s));
  }
  const TrainerParams tp = trainer_params(p.config, p.episode, p.seed);
  MagniRobotIO io(nh, pnh, io_params);
  Telemetry telemetry(nh, io_params.odom_frame, p.episode.episode_length_m);
  ROS_INFO(
      "qrecover: config %s, %s %zu episodes, reset %s, period %.3f s, speed %.2f m/s, "
      "latency %.3f s",
      p.config.name.c_str(), to_string(p.mode), p.episodes, magni::to_string(io_params.reset),
      io_params.control_period_s, p.config.speed_m_s, p.config.latency_s);
  return with_trainer(p.config, tp,
                      [&](auto& trainer) { return learn(trainer, p, io, telemetry, store); });
}

/// Under roslaunch, a finished learner ends the launch as Ctrl-C would: roslaunch then stops every
/// node in order, instead of announcing a "REQUIRED process has died" when the required
/// learner exits normally. Returns once roslaunch has asked this node to stop (or after 5 s).
void end_parent_launch() {
  const pid_t parent = ::getppid();
  std::ifstream cmdline("/proc/" + std::to_string(parent) + "/cmdline");
  const std::string text((std::istreambuf_iterator<char>(cmdline)),
                         std::istreambuf_iterator<char>());
  if (text.find("roslaunch") == std::string::npos || ::kill(parent, SIGINT) != 0) {
    return;  // not started by roslaunch (rosrun, a test, a launch-prefix wrapper)
  }
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
  while (!MagniRobotIO::stop_requested() && ros::WallTime::now() < end) {
    ros::WallDuration(0.02).sleep();
  }
}

}  // namespace

int main(int argc, char** argv) {
  magni::init_node(argc, argv, "qrecover_magni_node", on_signal);
  const int status = magni::run_reporting_errors("qrecover_magni_node", run_node);
  if (status == 0) {
    end_parent_launch();
  }
  ros::shutdown();
  return status;
}
