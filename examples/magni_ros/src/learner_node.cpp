// qrecover_magni_node: learns, by tabular Q-learning, to drive a straight line or a route (~route,
// ~path_topic: a nav_msgs/Path) on a Magni (or the fake Magni), with any named learner
// configuration of the simulator; a closed route is driven reset-free, an episode a lap.
//
// Publishes /qrecover/episode (std_msgs/String, one JSON object per episode),
// /qrecover/target_path (the line or the route) and /qrecover/trajectory (nav_msgs/Path),
// /qrecover/markers (visualization_msgs/MarkerArray: combined angle, state, action).
// Parameters: docs/magni.md.
#include "learner_params.hpp"
#include "learner_telemetry.hpp"
#include "path_route.hpp"

#include "qrecover_magni/magni_robot_io.hpp"
#include "qrecover_magni/node_main.hpp"
#include "qrecover_magni/ros_conversions.hpp"
#include "qrecover_magni/ros_params.hpp"

#include "qrecover_examples/trajectory_csv.hpp"

#include <qrecover/config/with_trainer.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/atomic_file.hpp>
#include <qrecover/io/learner_file.hpp>
#include <qrecover/io/learner_store.hpp>
#include <qrecover/io/table_lock.hpp>
#include <qrecover/robot/lane_shield.hpp>
#include <qrecover/robot/route_driver.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover/training/statistics.hpp>

#include <fmt/format.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace qrecover;
using magni::driven_m;
using magni::episode_json;
using magni::episode_line;
using magni::EpisodeDetection;
using magni::MagniRobotIO;
using magni::NodeParams;
using magni::read_params;
using magni::Telemetry;
namespace fs = std::filesystem;

void on_signal(int /*sig*/) { MagniRobotIO::request_stop(); }

/// The line of the current episode, which begin_episode may move (shuttle, operator).
struct CurrentPath {
  const MagniRobotIO* io;
  PathError project(const Pose2D& pose) const noexcept { return io->path().project(pose); }
  static constexpr double length() noexcept { return std::numeric_limits<double>::infinity(); }
};

using MagniRoute = RouteDriver<MagniRobotIO>;

/// What the episode beginning drives, for RViz.
void show_target(Telemetry& telemetry, const MagniRobotIO& io) { telemetry.begin(io.path()); }
void show_target(Telemetry& telemetry, const MagniRoute& route) { telemetry.begin(route.route()); }

/// Calls `fn(drive, path)` with what the node drives: `route` through a RouteDriver (its corners
/// turned as the shuttle turns, to 1 degree), else the line of the reset mode.
template <class Fn>
int with_drive(MagniRobotIO& io, const std::optional<Route>& route, std::size_t laps, Fn&& fn) {
  if (!route) {
    const CurrentPath path{&io};
    return fn(io, path);
  }
  RouteDriverParams params;
  params.evaluation_laps = laps;
  params.turn = io.params().shuttle_turn();
  params.turn.tolerance_rad = RouteDriverParams::corner_turn().tolerance_rad;
  MagniRoute drive(io, *route, params);
  return fn(drive, drive.path());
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

/// The library's refusal of a table learnt at another speed, with the parameters that settle it.
[[noreturn]] void refuse_other_speed(const io::TableMismatchError& e, const io::SpeedChange& speed,
                                     EpisodeMode mode) {
  const ros::NodeHandle pnh("~");
  std::string advice = fmt::format(
      "To go on with this table set {} to {} (speed:={}), or set {} to true to use it at {} m/s",
      pnh.resolveName("speed"), speed.in_file_m_s, speed.in_file_m_s,
      pnh.resolveName("use_other_speed"), speed.running_m_s);
  if (mode == EpisodeMode::train) {
    advice += fmt::format(
        "; to learn at {} m/s give that speed its own table (another {}) or set {} to true to "
        "start this file afresh (the old table kept as {}.bak)",
        speed.running_m_s, pnh.resolveName("qtable_path"), pnh.resolveName("force_new"),
        io::quoted_name(e.file()));
  }
  throw io::TableFileError(e.file(), 0, fmt::format("{}. {}", e.cause(), advice));
}

template <class TrainerT, class Drive, class PathT>
int learn(TrainerT& trainer, const NodeParams& p, MagniRobotIO& io, Drive& drive, const PathT& path,
          Telemetry& telemetry, std::optional<io::LearnerStore>& store) {
  if (store) {
    io::StoreStart start;
    try {
      start = store->start(trainer);
    } catch (const io::TableMismatchError& e) {
      if (e.speed_change()) {
        refuse_other_speed(e, *e.speed_change(), p.mode);
      }
      throw;
    }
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
  std::string csv(trajectory_csv_header);
  // A regular file is replaced whole after each episode; a stream (this process's standard
  // output or error) is given only the rows it has not had yet, and /dev/null nothing.
  const bool csv_is_file = !p.trajectory_csv.empty() &&
                           io::output_target(p.trajectory_csv, true) == io::OutputTarget::file;
  bool learned = false;
  std::size_t done = 0;  ///< every episode that began, the last one perhaps cut short
  bool cut_short = false;
  double driven_total_m = 0.0;  ///< by this node, in every episode
  LatencyFitReport latency_report;

  const auto on_step = [&](const StepEvent& e) {
    if (e.step == 0) {
      show_target(telemetry, drive);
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
    if (const std::optional<std::string> line =
            latency_report.after_episode(trainer.lane().latency())) {
      ROS_WARN("qrecover: %s: measure the latency (qrecover_latency_probe) and set ~latency_s",
               line->c_str());
    }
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
  const SessionResult result =
      run_session(trainer, drive, path, session, record, on_episode, on_step);
  const std::string episodes_run =
      fmt::format("{} episodes ({} training, {} evaluations{})", done, result.training_episodes,
                  result.evaluations, cut_short ? ", and one cut short" : "");

  io.stop_and_flush();
  report_latency(io);
  if (const std::optional<std::string> fault = io.fault()) {
    ROS_ERROR("qrecover: %s; stopped after %s", fault->c_str(), episodes_run.c_str());
    return 3;
  }
  if (const std::optional<std::string> reason = magni::master_shutdown_reason()) {
    // Most often another node registered under this name: not a normal end.
    ROS_ERROR(
        "qrecover: the master shut this node down from outside (%s: another node "
        "started as %s?); zero velocity sent; stopped after %s",
        reason->c_str(), ros::this_node::getName().c_str(), episodes_run.c_str());
    return 4;
  }
  if (!ros::ok()) {
    ROS_ERROR("qrecover: roscpp shut down; stopped after %s", episodes_run.c_str());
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
    store = io::LearnerStore::open(
        p.qtable_path, p.config,
        {use, p.force_new, p.use_other_speed ? io::OtherSpeed::use : io::OtherSpeed::refuse});
    for (const fs::path& stale : store->removed_temporaries()) {
      ROS_INFO("qrecover: removed %s: a temporary file left by a save that was killed",
               stale.string().c_str());
    }
  }
  magni::MagniIOParams io_params = magni::MagniIOParams::from_ros(pnh);
  io_params.shuttle_latency_s = p.config.latency_s;  // the shuttle's and the corners' turns
  magni::require_route_resets(p, pnh, io_params.reset == magni::EpisodeReset::shuttle);
  if (!p.path_topic.empty()) {
    p.route =
        magni::wait_for_path_route(nh, p.path_topic, p.path_corner_radius_m, io_params.odom_frame);
    if (!p.route) {
      ROS_INFO("qrecover: stopped on request before a route arrived");
      return 0;
    }
  }
  magni::fit_episode(p, pnh, io_params.control_period_s, p.route ? &*p.route : nullptr);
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
  const std::string drives =
      !p.route ? std::string("the line")
               : fmt::format("the {} route {} ({:.2f} m{})", p.route->closed() ? "closed" : "open",
                             p.path_topic.empty() ? p.route_name : nh.resolveName(p.path_topic),
                             p.route->length(), p.route->closed() ? ", reset-free laps" : "");
  ROS_INFO(
      "qrecover: config %s, %s %zu episodes on %s, reset %s, period %.3f s, speed %.2f m/s, "
      "latency %.3f s",
      p.config.name.c_str(), to_string(p.mode), p.episodes, drives.c_str(),
      magni::to_string(io_params.reset), io_params.control_period_s, p.config.speed_m_s,
      p.config.latency_s);
  return with_trainer(p.config, tp, [&](auto& trainer) {
    return with_drive(io, p.route, p.laps, [&](auto& drive, const auto& path) {
      return learn(trainer, p, io, drive, path, telemetry, store);
    });
  });
}

/// ~exit_status_file: roslaunch returns 0 whatever its nodes return, so a script reads the
/// learner's status there. "" when unset.
std::string exit_status_file() {
  const ros::NodeHandle pnh("~");
  try {
    return magni::param_or<std::string>(pnh, "exit_status_file", "");
  } catch (const std::exception& e) {
    ROS_ERROR("qrecover: %s", e.what());
    return {};
  }
}

/// The status and a newline, replacing the file whole (a script may read it at any time).
void write_exit_status(const std::string& file, int status) {
  try {
    io::write_output_file(file, fmt::format("{}\n", status));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qrecover_magni_node: could not write the exit status %d to %s: %s\n",
                 status, file.c_str(), e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  magni::init_node(argc, argv, "qrecover_magni_node", on_signal);
  // A status left by an earlier run must not pass for this one's (a killed node writes none).
  const std::string status_file = exit_status_file();
  if (!status_file.empty()) {
    std::error_code ignored;
    fs::remove(status_file, ignored);
  }
  const int status = magni::run_reporting_errors("qrecover_magni_node", run_node);
  if (status == 2) {  // refused or failed: whatever drove the base before this node, stop it
    const ros::NodeHandle pnh("~");
    magni::send_exit_zero(ros::NodeHandle(), pnh.param<std::string>("cmd_vel_topic", "cmd_vel"));
  }
  if (!status_file.empty()) {
    write_exit_status(status_file, status);
  }
  if (status == 0) {
    magni::end_parent_launch(&MagniRobotIO::stop_requested);
  }
  ros::shutdown();
  return status;
}
