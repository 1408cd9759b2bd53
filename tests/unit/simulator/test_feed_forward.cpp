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
