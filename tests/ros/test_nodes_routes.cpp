// The learner node on routes against the fake Magni, over a real rosmaster: it learns the rounded
// square reset-free (one reset, then lap after lap) and shows the route; it follows a
// nav_msgs/Path that another node publishes, and refuses one in another frame naming it; route
// parameters that do not go together are refused before the robot moves.
#include "qrecover_ros_test/nodes_world.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/named_routes.hpp>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace qrecover_ros_test;

namespace {

/// How often `part` occurs in `text`.
std::size_t count_of(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) {
    ++n;
  }
  return n;
}

/// A planner's path: 1.5 m along +x, a quarter circle of 1 m to the left sampled every 5 degrees,
/// 1.5 m along +y; a pose every 10 cm on the straights, the corner points repeated once (as
/// planners do).
nav_msgs::Path planner_path(const std::string& frame) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  const auto add = [&path, &frame](double x, double y) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = frame;
    p.pose.position.x = x;
    p.pose.position.y = y;
    p.pose.orientation.w = 1.0;
    path.poses.push_back(p);
  };
  for (int i = 0; i <= 15; ++i) {
    add(0.1 * i, 0.0);
  }
  for (int deg = 0; deg <= 90; deg += 5) {
    const double a = qrecover::deg_to_rad(static_cast<double>(deg));
    add(1.5 + std::sin(a), 1.0 - std::cos(a));
  }
  for (int i = 0; i <= 15; ++i) {
    add(2.5, 1.0 + 0.1 * i);
  }
  return path;
}

}  // namespace

TEST_CASE(
    "nodes: best learns the rounded square reset-free against a fake Magni with latency and noise "
    "and a motor ratio and shows the route",
    "[ros]") {
  World w(/*sim_time=*/true);
  // The simulator's realistic Magni (docs/routes.md), x5.
  w.start_fake({"_route:=rounded-square", "_latency_s:=0.2", "_turn_noise_deg_s:=3",
                "_motor_ratio:=0.9", "_bias_deg_s:=-10", "_acceleration_limits:=true",
                "_pose_noise_m:=0.005", "_time_scale:=5"});
  // Simulated (1000 seeds, docs/magni_tests.md) every seed learns within 4 laps, and with 0.1 s
  // more latency than the learner is told (ROS scheduling at x5 adds far less) within 6.
  const std::size_t budget = 6;
  w.start_learner({"_route:=rounded-square", "_latency_s:=0.2",
                   "_episodes:=" + std::to_string(budget), "_eval_every:=1",
                   "_stop_when_passed:=true"});
  const std::vector<Episode> episodes =
      require_learned_within(w, budget, 330.0, "best on the rounded square");
  // A lap an episode: each ends a lap further round (its progress the route's length).
  const double lap_m = qrecover::named_route("rounded-square").length();
  for (const Episode& e : episodes) {
    CHECK(field(e.json, "end") == "terminated");
    CHECK(number_field(e.json, "progress_m") == Approx(lap_m).margin(0.3));
  }
  const std::string learner_log = w.learner.log_text();
  CHECK(has(learner_log, "on the closed route rounded-square"));
  w.fake.stop();
  // Reset-free: the fake was placed at the start once, before the first lap.
  CHECK(count_of(w.fake.log_text(), "qrecover_fake_magni: reset ") == 1);
  // The route for RViz: a point every 5 cm round the lap, closed.
  const std::vector<Probe::Target> targets = w.probe->target_shapes();
  REQUIRE(!targets.empty());
  CHECK(targets.front().poses >= static_cast<std::size_t>(lap_m / 0.05));
  CHECK(targets.front().first_x == Approx(targets.front().last_x).margin(1e-9));
  CHECK(targets.front().first_y == Approx(targets.front().last_y).margin(1e-9));
}

TEST_CASE(
    "nodes: a nav_msgs/Path published by another node is followed and one in another frame is "
    "refused naming it",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake(
      {"_bias_deg_s:=-10", "_time_scale:=5", "_latency_s:=0", "_acceleration_limits:=false"});
  ros::Publisher plan = w.nh->advertise<nav_msgs::Path>("plan", 1, /*latch=*/true);
  plan.publish(planner_path("map"));
  const std::string refused =
      refused_before_moving(w, {"_path_topic:=/plan", "_episodes:=1"}, "refused.log");
  CHECK(has(refused, "the nav_msgs/Path on /plan: is in frame 'map'"));
  CHECK(has(refused, "(~odom_frame)"));

  // Simulated (1000 seeds, docs/magni_tests.md) every seed learns in its first lap, and with
  // 0.1 s of latency the learner is not told within 4.
  plan.publish(planner_path("odom"));
  w.start_learner(
      {"_path_topic:=/plan", "_episodes:=4", "_eval_every:=1", "_stop_when_passed:=true"});
  const std::vector<Episode> episodes = require_learned_within(w, 4, 240.0, "best on /plan");
  // The route is the path: 1.5 + pi/2 + 1.5 m, open, every episode from its start (the reset).
  const double length_m = 3.0 + qrecover::pi / 2.0;
  for (const Episode& e : episodes) {
    CHECK(field(e.json, "end") == "terminated");
    CHECK(number_field(e.json, "progress_m") == Approx(length_m).margin(0.2));
  }
  CHECK(has(w.learner.log_text(), "on the open route /plan"));
  const std::vector<Probe::Target> targets = w.probe->target_shapes();
  REQUIRE(!targets.empty());
  CHECK(targets.back().first_x == Approx(0.0).margin(1e-6));
  CHECK(targets.back().last_x == Approx(2.5).margin(1e-3));
  CHECK(targets.back().last_y == Approx(2.5).margin(1e-3));
}

TEST_CASE(
    "nodes: route parameters that name no route or do not go together are refused naming the "
    "parameter",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});
  const std::filesystem::path file = w.dir.path() / "aisle.csv";
  std::ofstream(file) << "x,y\n0,0\n4,nowhere\n";
  const std::string bad_file =
      refused_before_moving(w, {"_route:=" + file.string(), "_episodes:=1"}, "r1.log");
  CHECK(has(bad_file, "/qrecover_magni_node/route"));
  CHECK(has(bad_file, file.string() + ":3"));
  const std::string unknown = refused_before_moving(w, {"_route:=loop", "_episodes:=1"}, "r2.log");
  CHECK(has(unknown, "line, square, rounded-square, figure-eight"));
  const std::string both =
      refused_before_moving(w, {"_route:=square", "_path_topic:=/plan", "_episodes:=1"}, "r3.log");
  CHECK(has(both, "/qrecover_magni_node/path_topic"));
  CHECK(has(both, "are two routes: give one"));
  const std::string shuttle = refused_before_moving(
      w, {"_route:=square", "_episode_reset:=shuttle", "_episodes:=1"}, "r4.log");
  CHECK(has(shuttle, "/qrecover_magni_node/episode_reset"));
  CHECK(has(shuttle, "not with /qrecover_magni_node/route"));
  const std::string open_laps =
      refused_before_moving(w, {"_route:=line", "_laps:=2", "_episodes:=1"}, "r5.log");
  CHECK(has(open_laps, "/qrecover_magni_node/laps"));
  CHECK(has(open_laps, "needs a closed route"));
}
