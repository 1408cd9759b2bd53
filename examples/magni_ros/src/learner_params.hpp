// The learner node's parameters: the learner (every field of the table of learner fields, over
// the named ~config), the session, the files; each checked before the robot moves.
#pragma once

#include <qrecover/config/learner_config.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/training/episode_record.hpp>

#include <ros/ros.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace qrecover::magni {

struct NodeParams {
  LearnerConfig config;
  EpisodeSettings episode;
  std::uint64_t seed = 0;
  EpisodeMode mode = EpisodeMode::train;
  std::size_t episodes = 30;  ///< training episodes (train) or evaluations (evaluate)
  std::size_t eval_every = 2;
  bool stop_when_passed = false;
  std::string qtable_path;
  bool force_new = false;        ///< keep an existing ~qtable_path file as FILE.bak and start fresh
  bool use_other_speed = false;  ///< use a ~qtable_path file learnt at another ~speed
  std::string trajectory_csv;
  /// ~route: a route name or file in the odometry frame ("": the line of the reset mode).
  std::string route_name;
  std::optional<Route> route;  ///< loaded from ~route
  /// ~path_topic: a nav_msgs/Path to wait for and follow instead ("": none).
  std::string path_topic;
  /// The largest radius of ~path_topic's corners; each takes at most half of each neighbouring
  /// segment (route_from_path), 0: turn in place.
  double path_corner_radius_m = 100.0;
  std::size_t laps = 1;  ///< of a closed route, per evaluation
};

/// Every parameter of ~ (pnh) but the robot's (MagniIOParams::from_ros); throws naming the
/// parameter and its value when one is wrong.
NodeParams read_params(const ros::NodeHandle& pnh);

/// Refuses ~episode_reset shuttle (`shuttle`) with a route (~route or ~path_topic): the
/// shuttle drives the line back and forth.
void require_route_resets(const NodeParams& p, const ros::NodeHandle& pnh, bool shuttle);

/// The episode for the robot's control period and, when the node drives one, `route`: an
/// episode is the route (a closed one's evaluation, ~laps laps), judged over its last lap, unless
/// ~episode_length_m or ~pass_window_m say otherwise; ~max_steps, unset, is three times the
/// decisions the episode needs. ~laps other than 1 needs a closed route.
void fit_episode(NodeParams& p, const ros::NodeHandle& pnh, double control_period_s,
                 const Route* route);

}  // namespace qrecover::magni
