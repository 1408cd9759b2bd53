// The path's feed-forward: the trainer's turn rate is a correction on top of v * curvature, so
// a table that never corrects (always the straight-on action) drives an arc as it drives a line.
#include <qrecover/action/feed_forward.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>

using qrecover::EpisodeMode;
using qrecover::Pose2D;
using qrecover::Route;
using qrecover::RouteTracker;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

/// A closed circle of `radius` starting at the origin heading +x (left turn when radius > 0).
Route circle(double radius) {
  const double r = std::fabs(radius);
  return Route::from_pieces(
      {qrecover::PathPiece::arc({0.0, 0.0, 0.0}, r,
                                radius > 0.0 ? qrecover::two_pi : -qrecover::two_pi)},
      true);
}

/// Every state prefers the straight-on action: the table never corrects.
template <class TrainerT>
void prefer_neutral(TrainerT& trainer) {
  auto& table = trainer.table();
  for (std::size_t s = 0; s < table.states(); ++s) {
    table.set_value(s, trainer.actions().neutral(), 1.0);
  }
}

}  // namespace

TEST_CASE("with_feed_forward adds v * curvature and leaves a straight path's command alone") {
  const qrecover::VelocityCommand c{0.2, -0.1};
  CHECK(qrecover::with_feed_forward(c, 0.0) == c);
  const qrecover::VelocityCommand arc = qrecover::with_feed_forward(c, 2.0);
  CHECK(arc.linear == 0.2);
  CHECK(arc.angular == Approx(-0.1 + 0.4));
  CHECK(qrecover::with_feed_forward(c, -1.0).angular == Approx(-0.1 - 0.2));
}

TEST_CASE("a command is fed forward with the path's mean curvature over the period it acts") {
  // 1 m straight on, then a quarter circle of 0.5 m turning left (curvature 2).
  const Route route =
      Route::from_pieces({qrecover::PathPiece::segment({0.0, 0.0}, {1.0, 0.0}),
                          qrecover::PathPiece::arc({1.0, 0.0, 0.0}, 0.5, 0.5 * qrecover::pi)},
                         false);
  const auto curvature_from = [&route](const Pose2D& pose, double distance_m) {
    return qrecover::feed_forward_curvature(route, pose, route.project(pose), distance_m);
  };
  const double period_m = 0.07;  // 0.35 m/s for 0.2 s
  CHECK(curvature_from({0.5, 0.0, 0.0}, period_m) == 0.0);
  // Acting across the arc's start: half the arc's, not none of it (the start's own curvature).
  CHECK(curvature_from({1.0 - 0.5 * period_m, 0.0, 0.0}, period_m) == Approx(1.0));
  // 1 cm left of the path and 5 degrees off its heading: the path's points all the same.
  CHECK(curvature_from({1.0 - 0.5 * period_m, 0.01, 0.09}, period_m) == Approx(1.0));
  const Pose2D on_arc = route.pose_at(1.3);
  CHECK(curvature_from(on_arc, period_m) == Approx(2.0));
  // A straight path gives exactly 0: a line's commands stay as they were, bit for bit.
  const qrecover::StraightLine line({0.0, 0.0}, 0.3);
  CHECK(qrecover::feed_forward_curvature(line, Pose2D{1.0, 0.2, 0.0},
                                         line.project(Pose2D{1.0, 0.2, 0.0}), period_m) == 0.0);
}

TEST_CASE("a table that never corrects, with the feed-forward, tracks an arc on the ideal robot") {
  for (const double radius : {1.0, -1.0, 0.5}) {
    CAPTURE(radius);
    const Route route = circle(radius);
    RouteTracker tracker(route);
    SimParams p;
    p.damage.bias_rad_s = 0.0;  // the ideal robot
    SimRobot robot(p);
    qrecover::EpisodeSettings episode;
    episode.episode_length_m = 0.9 * route.length();
    auto trainer = qrecover::presets::basic_trainer(1, 0.2, episode);
    prefer_neutral(trainer);
    const qrecover::EpisodeRecord r = trainer.run_episode(robot, tracker, EpisodeMode::evaluate);
    CHECK(r.summary.end == qrecover::EpisodeEnd::terminated);
    CHECK(r.summary.guarded_steps == 0);
    // Without the feed-forward the robot drives straight off the circle: metres, not microns.
    CHECK(r.summary.max_abs_cross_track_m < 1e-6);
  }
}

TEST_CASE("act() sends the feed-forward of the path where the robot is") {
  const Route route = circle(0.5);
  RouteTracker tracker(route);
  auto trainer = qrecover::presets::basic_trainer(1, 0.2);
  prefer_neutral(trainer);
  trainer.begin_acting();
  const qrecover::VelocityCommand c = trainer.act(Pose2D{0.0, 0.0, 0.0}, tracker);
  CHECK(c.linear == Approx(0.2));
  CHECK(c.angular == Approx(0.2 / 0.5));
}
