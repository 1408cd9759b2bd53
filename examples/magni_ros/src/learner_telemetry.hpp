// What the learner node tells about its episodes: the topics (the target line, the trajectory,
// the markers, one JSON object per episode) and the one log line a person reads per episode.
#pragma once

#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/training/episode_record.hpp>

#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::magni {

/// The topics that show what the learner does.
class Telemetry {
public:
  Telemetry(ros::NodeHandle& nh, std::string frame, double episode_length_m);
  /// The target line of the episode beginning.
  void begin(const StraightLine& line);
  /// The route of the episode beginning (a point every 5 cm).
  void begin(const Route& route);
  /// One step: the trajectory so far (every 10th step) and the markers.
  void step(const Pose2D& pose, double combined_angle, std::size_t state, std::size_t action,
            const VelocityCommand& cmd);
  /// The whole trajectory and the episode's JSON.
  void end(const EpisodeRecord& record, const std::string& json);

private:
  void publish_target(const nav_msgs::Path& target);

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
                std::size_t upto = std::numeric_limits<std::size_t>::max());

/// The detector's report of an episode, for its JSON and its log lines.
struct EpisodeDetection {
  std::size_t count = 0;
  std::optional<std::size_t> step;
  double driven_m = 0.0;  ///< by this node when the first one came
};

/// The episode's JSON object for /qrecover/episode.
std::string episode_json(const EpisodeSummary& s, std::size_t training_episodes, bool learned,
                         const std::string& config, double driven_total_m,
                         const EpisodeDetection& detection);

/// The one line a person reads per episode; the JSON topic carries the rest.
std::string episode_line(const EpisodeSummary& s, std::size_t training_episodes,
                         const std::optional<std::size_t>& learned_after,
                         const EpisodeDetection& detection);

}  // namespace qrecover::magni
