// Driving routes in the simulator: a closed route's episodes are laps, one after the other with
// no reset; an open route's start where it starts; a turn-in-place corner stops and turns the
// robot on the corner.
#include "support/qrecover_test/straight_on.hpp"

#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/named_routes.hpp>
#include <qrecover_sim/route_drive.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

using qrecover::EpisodeEnd;
using qrecover::EpisodeMode;
using qrecover::EpisodeRecord;
using qrecover::Route;
using qrecover::sim::RouteRobot;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

/// The ideal robot placed at the start of `route`.
SimParams ideal_at_start(const Route& route) {
  SimParams p;
  p.damage.bias_rad_s = 0.0;
  p.start = route.start_pose();
  return p;
}

double gap_m(const qrecover::Pose2D& a, const qrecover::Pose2D& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

TEST_CASE("on a closed route every episode is a lap, the next starting where the last ended") {
  const Route route = qrecover::named_route("rounded-square");
  SimRobot sim(ideal_at_start(route));
  RouteRobot robot(sim, route, /*evaluation_laps=*/2);
  auto trainer = qrecover_test::straight_on_trainer(2.0 * route.length());
  EpisodeRecord first;
  trainer.run_episode(robot, robot.path(), EpisodeMode::train, first);
  REQUIRE(first.summary.end == EpisodeEnd::terminated);
  CHECK(first.summary.progress_m >= route.length());
  CHECK(first.summary.progress_m < route.length() + 0.05);
  const qrecover::Pose2D end = sim.true_pose();
  EpisodeRecord second;
  trainer.run_episode(robot, robot.path(), EpisodeMode::train, second);
  CHECK(gap_m(second.summary.start_pose, end) < 1e-9);  // no teleport between laps
  CHECK(second.summary.end == EpisodeEnd::terminated);
  CHECK(second.summary.progress_m < route.length() + 0.05);
  EpisodeRecord evaluation;
  trainer.run_episode(robot, robot.path(), EpisodeMode::evaluate, evaluation);
  CHECK(evaluation.summary.end == EpisodeEnd::terminated);
  CHECK(evaluation.summary.progress_m >= 2.0 * route.length());  // --laps 2
  // Counted away from the corners only (this table never corrects: the arcs' ends leave it
  // centimetres off).
  CHECK(robot.evaluation().away_from_corners_max_m > 0.0);
  CHECK(robot.evaluation().away_from_corners_max_m <= evaluation.summary.max_abs_cross_track_m);
  CHECK(sim.training_episodes_begun() == 2);
}

TEST_CASE("an open route starts every episode at its start") {
  const Route route = Route::from_waypoints({{{0.0, 0.0}, 0.0}, {{2.0, 0.0}, 0.0}});
  SimRobot sim(ideal_at_start(route));
  RouteRobot robot(sim, route);
  auto trainer = qrecover_test::straight_on_trainer(route.length());
  for (int i = 0; i < 2; ++i) {
    EpisodeRecord r;
    trainer.run_episode(robot, robot.path(), EpisodeMode::train, r);
    CHECK(r.summary.end == EpisodeEnd::terminated);
    CHECK(gap_m(r.summary.start_pose, route.start_pose()) < 1e-9);
  }
}

TEST_CASE("at a turn-in-place corner the robot stops on it and turns to the way out") {
  const Route route = qrecover::named_route("square");
  SimRobot sim(ideal_at_start(route));
  RouteRobot robot(sim, route);
  auto trainer = qrecover_test::straight_on_trainer(route.length());
  EpisodeRecord lap;
  trainer.run_episode(robot, robot.path(), EpisodeMode::evaluate, lap);
  CHECK(lap.summary.end == EpisodeEnd::terminated);
  const qrecover::CornerError& c = robot.evaluation().corner;
  CHECK(c.corners >= 3);  // the last corner, at the lap's end, may come with the next lap
  CHECK(c.heading_rad < qrecover::deg_to_rad(2.0));
  // On the corner, but for the sideways drift of a table that never corrects (a turn's
  // 1-degree tolerance over a 4 m side is 7 cm).
  CHECK(c.position_m < 0.05);
  CHECK(robot.turns_timed_out() == 0);
  double largest_turn_in_a_step = 0.0;
  trainer.run_episode(
      robot, robot.path(), EpisodeMode::train, lap, [&](const qrecover::StepEvent& e) {
        largest_turn_in_a_step =
            std::max(largest_turn_in_a_step,
                     std::fabs(qrecover::wrap_angle(e.next.pose.yaw - e.observation.pose.yaw)));
      });
  CHECK(lap.summary.end == EpisodeEnd::terminated);
  CHECK(robot.corners().corners >= 6);
  // No step spans a turn: the pose after each is missing to the trainer, which learns nothing
  // across it.
  CHECK(largest_turn_in_a_step < qrecover::deg_to_rad(30.0));
}

TEST_CASE("a lap that ends as the robot stops at the seam's corner turns there to the next side") {
  // The square's lap starts and ends on a corner. When the lap's goal is reached as the robot
  // stops there, the next lap still owes that corner's turn: it used to aim past it and turn
  // to the next corner's heading (90 degrees off, then 4 m from the corner it turned for).
  const Route route = qrecover::named_route("square");
  SimRobot sim(ideal_at_start(route));
  RouteRobot robot(sim, route);
  auto trainer = qrecover_test::straight_on_trainer(route.length());
  constexpr std::size_t laps = 6;
  for (std::size_t i = 0; i < laps; ++i) {
    EpisodeRecord lap;
    trainer.run_episode(robot, robot.path(), EpisodeMode::train, lap);
    CAPTURE(i);
    REQUIRE(lap.summary.end == EpisodeEnd::terminated);
  }
  const qrecover::CornerError& all = robot.corners();
  CHECK(all.corners >= 4 * laps - 1);  // the last lap's seam corner comes with the next lap
  CHECK(all.heading_rad < qrecover::deg_to_rad(2.0));
  // On the corner it turned for, but for the drift of a table that never corrects (0.27 m
  // after 6 laps); the corner after it is a side, 4 m, away.
  CHECK(all.position_m < 0.5);
}

TEST_CASE("a lap started just behind the seam's corner does not turn there at the first tick") {
  // The square's start is a corner: a start pose a few millimetres behind it (the start's
  // noise) lies closer to the last side than to the first. The robot faces the first side
  // already; it used to take the seam's corner for the one ahead and turn at the first tick
  // (a fifth corner; on the realistic Magni in a 10 cm lane, seeds that left it).
  const Route route = qrecover::named_route("square");
  const qrecover::RouteCorner& seam = route.corners().back();
  REQUIRE(seam.progress == Approx(route.length()));
  SimParams p = ideal_at_start(route);
  constexpr double behind_m = 0.003;
  p.start.x -= behind_m * (std::cos(seam.heading_out) + std::cos(seam.heading_in));
  p.start.y -= behind_m * (std::sin(seam.heading_out) + std::sin(seam.heading_in));
  SimRobot sim(p);
  REQUIRE(route.project(sim.true_pose()).progress > route.length() - 0.01);  // the last side's
  RouteRobot robot(sim, route);
  auto trainer = qrecover_test::straight_on_trainer(route.length());
  EpisodeRecord lap;
  trainer.run_episode(robot, robot.path(), EpisodeMode::evaluate, lap);
  REQUIRE(lap.summary.end == EpisodeEnd::terminated);
  const qrecover::CornerError& c = robot.corners();
  CHECK(c.corners == 4);  // the lap's four, the seam's at its end
  CHECK(c.heading_rad < qrecover::deg_to_rad(2.0));
  CHECK(c.position_m < 0.05);
  CHECK(lap.summary.max_abs_cross_track_m < 0.05);
}

TEST_CASE("near a turn-in-place corner a pose off the line in is judged from the line in") {
  // 3 cm before the square's first corner and 9 cm to the left of the line in, a pose is
  // nearer the next side than the line in. The robot stops at the corner along the line in:
  // the trainer and the lane used to see it 3 cm off the next side, 90 degrees off its
  // heading (the lane's prediction under-read an ideal robot's excursion by 6 cm, 102 mm in a
  // 10 cm lane), and the stop came 9 cm early.
  const Route route = qrecover::named_route("square");
  const qrecover::RouteCorner& first = route.corners().front();
  REQUIRE(first.heading_in == Approx(0.0).margin(1e-12));
  SimParams p = ideal_at_start(route);
  p.start = {first.position.x - 0.5, first.position.y, 0.0};  // half a metre before it
  SimRobot sim(p);
  RouteRobot robot(sim, route);
  REQUIRE(robot.begin_episode({0, EpisodeMode::train}));
  const qrecover::Pose2D near_corner{first.position.x - 0.03, first.position.y + 0.09, 0.0};
  REQUIRE(std::fabs(route.project(near_corner).cross_track) < 0.05);  // the next side's
  const qrecover::PathError e = robot.path().project(near_corner);
  CHECK(e.cross_track == Approx(0.09));
  CHECK(e.heading_error == Approx(0.0).margin(1e-12));
  CHECK(e.progress == Approx(0.5 - 0.03));  // from where the episode began
  const std::optional<double> to_go = robot.path().to_corner(near_corner);
  REQUIRE(to_go);
  CHECK(*to_go == Approx(0.03));
}
