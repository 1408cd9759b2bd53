// The learner node's parameters: the learner (every field of the table of learner fields, over
// the named ~config), the session, the files; each checked before the robot moves.
#pragma once

#include <qrecover/config/learner_config.hpp>
#include <qrecover/training/episode_record.hpp>

#include <ros/ros.h>

#include <cstddef>
#include <cstdint>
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
  bool force_new = false;  ///< keep an existing ~qtable_path file as FILE.bak and start fresh
  std::string trajectory_csv;
};

/// Every parameter of ~ (pnh) but the robot's (MagniIOParams::from_ros); throws naming the
/// parameter and its value when one is wrong.
NodeParams read_params(const ros::NodeHandle& pnh);

}  // namespace qrecover::magni
