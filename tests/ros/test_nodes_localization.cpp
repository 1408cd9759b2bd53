// The learner node in a localizer's frame (~odom_frame map) against the fake Magni with a flat
// tyre: its odometry says it drives straight while it curves. The fake publishes the map -> odom
// correction a localizer would, computed from its truth (5 Hz, 2 cm, 1 deg, 0.2 s late). The
// node learns the true line, judged here on the fake's ~true_odom, and holds the robot still
// when the map frame stops.
#include "qrecover_ros_test/nodes_world.hpp"

#include <catch2/catch.hpp>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

using namespace qrecover_ros_test;

namespace {

/// What the fake's truth and odometry did in each episode of the learner: true poses and the
/// odometry's are gathered until the learner reports the episode, on one queue and thread so
/// that they stay in the order they came.
class TruthByEpisode {
public:
  struct Record {
    std::string mode;
    bool passed = false;              ///< as the learner judged it, on the pose it saw
    double true_max_abs_y_m = 0.0;    ///< the truth's worst |y| over the pass window
    double odometry_final_y_m = 0.0;  ///< where the odometry put the robot at the end
    double true_final_y_m = 0.0;
  };

  TruthByEpisode(ros::NodeHandle& nh, double window_from_m) : window_from_m_(window_from_m) {
    truth_ = listener_.subscribe<nav_msgs::Odometry>(nh, "qrecover_fake_magni/true_odom", this,
                                                     &TruthByEpisode::on_truth);
    odometry_ =
        listener_.subscribe<nav_msgs::Odometry>(nh, "odom", this, &TruthByEpisode::on_odometry);
    episode_ = listener_.subscribe<std_msgs::String>(nh, "qrecover/episode", this,
                                                     &TruthByEpisode::on_episode);
    listener_.start();
  }
  ~TruthByEpisode() { listener_.stop(); }

  std::vector<Record> records() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return records_;
  }

private:
  void on_truth(const nav_msgs::Odometry::ConstPtr& m) {
    const double x = m->pose.pose.position.x;
    const double y = m->pose.pose.position.y;
    const std::lock_guard<std::mutex> lock(mutex_);
    // An episode's truth begins at the reset that puts the robot back at the start.
    started_ = started_ || x < 0.5;
    if (started_ && x >= window_from_m_) {
      current_.true_max_abs_y_m = std::max(current_.true_max_abs_y_m, std::fabs(y));
    }
    current_.true_final_y_m = y;
  }
  void on_odometry(const nav_msgs::Odometry::ConstPtr& m) {
    const std::lock_guard<std::mutex> lock(mutex_);
    current_.odometry_final_y_m = m->pose.pose.position.y;
  }
  void on_episode(const std_msgs::String::ConstPtr& m) {
    const std::lock_guard<std::mutex> lock(mutex_);
    current_.mode = field(m->data, "mode");
    current_.passed = field(m->data, "passed") == "true";
    records_.push_back(current_);
    current_ = Record{};
    started_ = false;
  }

  double window_from_m_;
  Listener listener_;
  ros::Subscriber truth_, odometry_, episode_;
  std::mutex mutex_;
  Record current_{};
  bool started_ = true;  // the first episode starts where the fake does
  std::vector<Record> records_;
};

/// The fake Magni with a flat tyre and a localizer (docs/magni.md), x5.
std::vector<std::string> flat_tyre_localized(std::vector<std::string> more) {
  std::vector<std::string> args{"_wheel_radius_scale:=0.97", "_localization_hz:=5",
                                "_localization_noise_m:=0.02", "_localization_latency_s:=0.2",
                                "_time_scale:=5"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

}  // namespace

TEST_CASE(
    "nodes: in the map frame against a fake Magni with a flat tyre and a 5 Hz correction best "
    "learns the true line on true_odom",
    "[ros]") {
  World w(/*sim_time=*/true);
  // The pass window: the last 3 m of the 4 m line (the learner's defaults).
  TruthByEpisode truth(*w.nh, 1.0);
  w.start_fake(flat_tyre_localized({}));
  // Simulated (docs/localization.md, 1000 seeds) every seed learns the true line within 10
  // training episodes, the median after 2.
  const std::size_t budget = 10;
  w.start_learner({"_odom_frame:=map", "_episodes:=" + std::to_string(budget), "_eval_every:=1",
                   "_stop_when_passed:=true"});
  require_learned_within(w, budget, 300.0, "map frame, flat tyre");
  const std::vector<TruthByEpisode::Record> records = truth.records();
  REQUIRE(!records.empty());
  const TruthByEpisode::Record& last = records.back();
  CHECK(last.mode == "evaluate");
  CHECK(last.passed);
  std::fprintf(stderr,
               "passing evaluation: true worst |y| over the window %.4f m, at the end true y "
               "%.4f m, odometry y %.4f m\n",
               last.true_max_abs_y_m, last.true_final_y_m, last.odometry_final_y_m);
  // On the floor the robot drove the line, within the pass band.
  CHECK(last.true_max_abs_y_m < 0.05);
  // While its odometry says it curved away: the learner followed the map, not the odometry.
  CHECK(std::fabs(last.odometry_final_y_m - last.true_final_y_m) > 0.1);
  // The learner's last command reached the base as a zero, and the fake's localizer ran.
  CHECK(base_last_received_zero(w));
  CHECK(has(w.fake.log_text(), "map -> odom corrections sent"));
}

TEST_CASE("nodes: when the map frame stops the robot stops and the learner names the correction",
          "[ros]") {
  World w(/*sim_time=*/true);
  // The last correction after 1 m driven: in the first episode, which is 4 m long.
  w.start_fake(flat_tyre_localized({"_localization_stop_after_m:=1"}));
  w.start_learner({"_odom_frame:=map", "_episodes:=20", "_eval_every:=0"});
  REQUIRE(wait_until([&] { return has(w.fake.log_text(), "correction stops"); }, 60.0));
  const Clock::time_point stopped = Clock::now();
  // The learner's ~localization_timeout_s is 2 s of wall time: a zero within it and a margin,
  // and nothing moving after it.
  const ZeroAfter z = zero_after_waiting(*w.probe, stopped, 3.0);
  REQUIRE(z.first_zero_s);
  CHECK(*z.first_zero_s < 2.5);
  CHECK(z.moving_after == 0);
  CHECK(w.learner.running());
  CHECK(has(w.learner.log_text(), "the localizer's correction tf map -> odom is"));
  CHECK(has(w.learner.log_text(), "more than ~localization_timeout_s 2 s (the localizer stopped)"));
}

TEST_CASE(
    "nodes: in the map frame best learns the rounded square reset-free against a fake Magni with "
    "a flat tyre and keeps the truth near the route",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake(flat_tyre_localized({"_route:=rounded-square"}));
  // Simulated (docs/localization.md, 1000 seeds, realistic Magni) every seed learns the true
  // route in its first lap; on odometry alone the truth strays up to 1.8 m from it.
  const std::size_t budget = 3;
  w.start_learner({"_route:=rounded-square", "_odom_frame:=map",
                   "_episodes:=" + std::to_string(budget), "_eval_every:=1",
                   "_stop_when_passed:=true"});
  require_learned_within(w, budget, 300.0, "map frame, flat tyre, rounded square");
  CHECK(has(w.learner.log_text(), "on the closed route rounded-square"));
  w.fake.stop();
  const std::string fake_log = w.fake.log_text();
  // Reset-free: placed at the start once; the laps went on in the map frame.
  CHECK(has(fake_log, "qrecover_fake_magni: reset 1: placed at the start"));
  CHECK(!has(fake_log, "qrecover_fake_magni: reset 2:"));
  // The whole run on the floor, learning laps too: the simulated worst over 1000 seeds is 70 mm.
  const std::string key = "largest |cross-track| from the route: ";
  const std::size_t at = fake_log.find(key);
  REQUIRE(at != std::string::npos);
  const double true_max_m = std::stod(fake_log.substr(at + key.size()));
  std::fprintf(stderr, "the truth's largest |cross-track| from the route: %.4f m\n", true_max_m);
  CHECK(true_max_m < 0.1);
}
