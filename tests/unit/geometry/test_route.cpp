// Routes: built from waypoints and pieces, projected across the seam of a lap and through
// figure-eight's crossing, and driven: a pose integrated along each named route stays on it.
#include <qrecover/concepts.hpp>
#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/arc.hpp>
#include <qrecover/geometry/named_routes.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/route.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::InvalidParameter;
using qrecover::named_route;
using qrecover::PathError;
using qrecover::PathPiece;
using qrecover::pi;
using qrecover::Pose2D;
using qrecover::Route;
using qrecover::RouteTracker;
using qrecover::RouteWaypoint;
using qrecover::RouteWaypointError;

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::Path<Route>);
static_assert(qrecover::Path<RouteTracker>);
#endif

namespace {
constexpr double eps = 1e-9;
}  // namespace

TEST_CASE("The named line reports the straight line's figures, to the bit") {
  const Route line = named_route("line");
  const qrecover::StraightLine straight;
  CHECK_FALSE(line.closed());
  CHECK(line.length() == 4.0);
  CHECK(line.corners().empty());
  for (double x = -1.0; x <= 5.5; x += 0.37) {
    for (double y = -0.4; y <= 0.4; y += 0.13) {
      const Pose2D pose{x, y, 0.7 * y - 0.1};
      const PathError a = straight.project(pose);
      const PathError b = line.project(pose);
      CHECK(a.cross_track == b.cross_track);
      CHECK(a.heading_error == b.heading_error);
      CHECK(a.path_heading == b.path_heading);
      CHECK(a.progress == b.progress);
      CHECK(b.curvature == 0.0);
    }
  }
}

TEST_CASE("The square: 16 m, closed, four turn-in-place corners") {
  const Route square = named_route("square");
  CHECK(square.closed());
  CHECK(square.length() == Approx(16.0));
  CHECK(square.pieces().size() == 4);
  const Pose2D start = square.start_pose();
  CHECK(start.x == 0.0);
  CHECK(start.y == 0.0);
  CHECK(start.yaw == 0.0);
  REQUIRE(square.corners().size() == 4);
  const double xs[] = {4.0, 4.0, 0.0, 0.0};
  const double ys[] = {0.0, 4.0, 4.0, 0.0};
  for (std::size_t i = 0; i < 4; ++i) {
    const qrecover::RouteCorner& c = square.corners()[i];
    CAPTURE(i);
    CHECK(c.position.x == Approx(xs[i]).margin(eps));
    CHECK(c.position.y == Approx(ys[i]).margin(eps));
    CHECK(c.progress == Approx(4.0 * static_cast<double>(i + 1)));
    CHECK(qrecover::wrap_angle(c.heading_out - c.heading_in) == Approx(pi / 2.0));
  }
  SECTION("at a corner the piece heading like the robot is taken") {
    const PathError arriving = square.project({4.0, 0.0, 0.0});
    CHECK(arriving.path_heading == Approx(0.0).margin(eps));
    const PathError turned = square.project({4.0, 0.0, pi / 2.0});
    CHECK(turned.path_heading == Approx(pi / 2.0));
    CHECK(turned.progress == Approx(4.0));
  }
  SECTION("the seam: progress wraps at the lap") {
    const PathError before = square.project({0.01, 0.02, -pi / 2.0});
    CHECK(before.progress == Approx(15.98));
    CHECK(before.cross_track == Approx(0.01));  // heading -y: +x is left
    const PathError after = square.project({0.02, -0.01, 0.0});
    CHECK(after.progress == Approx(0.02));
    CHECK(after.cross_track == Approx(-0.01));
    const PathError at = square.project({0.0, 0.0, 0.0});
    CHECK(at.progress == 0.0);
  }
}

TEST_CASE("The rounded square: tangent arcs of 0.5 m, no corner to stop at") {
  const Route rounded = named_route("rounded-square");
  CHECK(rounded.closed());
  CHECK(rounded.corners().empty());
  CHECK(rounded.length() == Approx(12.0 + pi));  // 4 x 3 m straight + 4 quarter circles
  const Pose2D start = rounded.start_pose();
  CHECK(start.x == Approx(0.5));
  CHECK(start.y == Approx(0.0).margin(eps));
  // On the arc of the corner (4, 0), centre (3.5, 0.5): 0.1 m outside it is right of the path.
  const double a = -pi / 4.0;
  const PathError e = rounded.project({3.5 + 0.6 * std::cos(a), 0.5 + 0.6 * std::sin(a), pi / 4.0});
  CHECK(e.cross_track == Approx(-0.1));
  CHECK(e.curvature == Approx(2.0));
  CHECK(e.path_heading == Approx(pi / 4.0));
  CHECK(e.heading_error == Approx(0.0).margin(eps));
  CHECK(e.progress == Approx(3.0 + pi / 8.0));
  // The lap ends on the arc of the corner at the origin.
  const PathError end =
      rounded.project({0.5 - 0.5 * std::sin(0.1), 0.5 - 0.5 * std::cos(0.1), 0.0});
  CHECK(end.progress == Approx(rounded.length() - 0.05));
}

TEST_CASE("A tracker follows a closed route across its seam and counts the lap") {
  const Route square = named_route("square");
  RouteTracker tracker(square, 1.0, 15.9);
  CHECK(tracker.project({0.01, 0.05, -pi / 2.0}).progress == Approx(15.95));
  CHECK(tracker.laps() == 0);
  CHECK(tracker.project({0.05, -0.01, 0.0}).progress == Approx(0.05));
  CHECK(tracker.laps() == 1);
  CHECK(tracker.total_progress() == Approx(16.05));
  CHECK(tracker.project({0.01, 0.05, -pi / 2.0}).progress == Approx(15.95));  // backwards
  CHECK(tracker.laps() == 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isnan(tracker.project({nan, 0.0, 0.0}).cross_track));
  CHECK(tracker.progress() == Approx(15.95));  // kept
  tracker.relocate({2.0, 4.1, pi});
  CHECK(tracker.progress() == Approx(10.0));
}

TEST_CASE("Figure-eight: a robot placed at the start is on the lap's start, not the other loop") {
  const Route eight = named_route("figure-eight");
  RouteTracker tracker(eight, 1.0, 5.0);
  // The start is the crossing: both loops pass it with one heading, at progress 0 and 2 pi; a
  // tracker relocated there follows the start's loop (the simulator's true pose once followed
  // the other loop, 1-2 m off the robot's).
  for (const double dy : {0.0, 0.005, -0.005}) {
    for (const double dx : {0.0, 0.005, -0.005}) {
      CAPTURE(dx, dy);
      tracker.relocate({dx, dy, 0.0});
      const double p = tracker.progress();
      CHECK(std::min(p, eight.length() - p) < 0.01);
      const Pose2D ahead = eight.pose_at(0.5);
      CHECK(std::fabs(tracker.project(ahead).cross_track) < 1e-9);
    }
  }
  // Elsewhere the closest point of the whole route wins over the hint.
  tracker.relocate(eight.pose_at(3.0));
  CHECK(tracker.progress() == Approx(3.0));
}

TEST_CASE("Figure-eight: near the crossing the tracker keeps the branch being driven") {
  const Route eight = named_route("figure-eight");
  CHECK(eight.closed());
  CHECK(eight.length() == Approx(4.0 * pi));
  CHECK(eight.corners().empty());
  // Just past the crossing on the right circle (centre (0, -1)), 2 cm to its left, towards
  // the left circle: the left circle's start is closer.
  const Pose2D pose{0.03, 0.02, 0.0};
  const PathError global = eight.project(pose);
  CHECK(global.progress < 0.1);  // the other branch: the start of the lap
  CHECK(global.curvature == Approx(1.0));

  RouteTracker tracker(eight, 1.0, 2.0 * pi - 0.01);  // arriving at the crossing
  const PathError e = tracker.project(pose);
  CHECK(e.progress == Approx(2.0 * pi + std::asin(0.03 / std::hypot(0.03, 1.02))));
  CHECK(e.curvature == Approx(-1.0));
  CHECK(e.cross_track == Approx(std::hypot(0.03, 1.02) - 1.0));  // outside a right turn: left
  CHECK(tracker.laps() == 0);
}

namespace {
/// Drives one lap of `route` from its start with the exact arc of each period: the path's
/// feed-forward v * curvature plus a small correction, stopping at each turn-in-place corner
/// and turning to its heading. Returns the largest |cross-track| and checks the progress.
double drive_lap(const Route& route) {
  const double v = 0.2;
  const double dt = 0.05;
  RouteTracker tracker(route);
  Pose2D pose = route.start_pose();
  PathError e = tracker.project(pose);
  double worst = 0.0;
  double previous = tracker.total_progress();
  std::size_t corner = 0;
  const std::size_t steps = 2 * static_cast<std::size_t>(route.length() / (v * dt));  // a bound
  for (std::size_t i = 0; i < steps && (corner < route.corners().size() ||
                                        tracker.total_progress() < route.length() - 1e-9);
       ++i) {
    double ds = v * dt;
    const bool at_corner = corner < route.corners().size() &&
                           route.corners()[corner].progress - tracker.total_progress() <= ds;
    if (at_corner) {
      ds = std::max(route.corners()[corner].progress - tracker.total_progress(), 0.0);
    }
    const double w = v * e.curvature - 2.0 * e.heading_error - 5.0 * e.cross_track;
    qrecover::integrate_arc(pose, ds / dt, w, dt);
    if (at_corner) {
      pose.yaw = route.corners()[corner].heading_out;  // the turn in place
      ++corner;
    }
    e = tracker.project(pose);
    worst = std::max(worst, std::fabs(e.cross_track));
    const double step = tracker.total_progress() - previous;
    CHECK(step >= -1e-9);
    CHECK(step <= 2.0 * v * dt);
    previous = tracker.total_progress();
  }
  CHECK(corner == route.corners().size());
  CHECK(tracker.total_progress() == Approx(route.length()).margin(1.5 * v * dt));
  return worst;
}
}  // namespace

TEST_CASE("A lap driven along each closed named route stays on it, progress growing") {
  for (const char* name : {"square", "rounded-square", "figure-eight"}) {
    CAPTURE(name);
    const double worst = drive_lap(named_route(name));
    CHECK(worst < 2e-3);
  }
}

TEST_CASE("Routes from waypoints: corners, closure, what does not fit") {
  using W = RouteWaypoint;
  SECTION("an open route with a rounded and an in-place corner") {
    const Route r =
        Route::from_waypoints({W{{0.0, 0.0}}, W{{2.0, 0.0}, 1.0}, W{{2.0, 2.0}}, W{{0.0, 2.0}}});
    CHECK_FALSE(r.closed());
    CHECK(r.length() == Approx(1.0 + pi / 2.0 + 1.0 + 2.0));
    REQUIRE(r.corners().size() == 1);
    CHECK(r.corners()[0].position.x == Approx(2.0));
    CHECK(r.corners()[0].position.y == Approx(2.0));
    CHECK(r.corners()[0].progress == Approx(2.0 + pi / 2.0));
    // Past the open end the last segment continues.
    CHECK(r.project({-1.0, 2.1, pi}).progress == Approx(r.length() + 1.0));
    CHECK(r.project({-1.0, 0.1, 0.0}).progress == Approx(-1.0));
  }
  SECTION("arcs that take a whole side are allowed: a circle of four quarter arcs") {
    const Route r =
        Route::from_waypoints({W{{0.0, 0.0}, 1.0}, W{{2.0, 0.0}, 1.0}, W{{2.0, 2.0}, 1.0},
                               W{{0.0, 2.0}, 1.0}, W{{0.0, 0.0}, 1.0}});
    CHECK(r.pieces().size() == 4);
    CHECK(r.length() == Approx(2.0 * pi));
    CHECK(r.project({1.0, 1.0 + 0.5, 0.0}).cross_track == Approx(0.5));
  }
  SECTION("CornerFit::shrink rounds a corner that does not fit with what fits") {
    // 4 m sides: a 2.5 m radius would take 2.5 m of each side at each end; half a side, 2 m,
    // is a 2 m radius at a right angle.
    const Route r = Route::from_waypoints(
        {W{{0.0, 0.0}}, W{{4.0, 0.0}, 2.5}, W{{4.0, 4.0}, 2.5}, W{{0.0, 4.0}}},
        qrecover::CornerFit::shrink);
    CHECK(r.length() == Approx(2.0 + pi + pi + 2.0));
    CHECK(r.project({1.0, 0.1, 0.0}).curvature == Approx(0.0));
    CHECK(r.project({3.0, 0.5, pi / 4.0}).curvature == Approx(0.5));
    // A planner's dense path: a 1 m circle sampled every 10 degrees, any radius asked for,
    // is driven as the circle (the feed-forward's curvature within 1 %).
    std::vector<W> circle;
    for (int deg = 0; deg <= 360; deg += 10) {
      const double a = deg_to_rad(static_cast<double>(deg == 360 ? 0 : deg));
      circle.push_back(W{{std::sin(a), 1.0 - std::cos(a)}, 5.0});
    }
    const Route c = Route::from_waypoints(circle, qrecover::CornerFit::shrink);
    CHECK(c.closed());
    CHECK(c.length() == Approx(2.0 * pi).epsilon(0.01));
    for (const double progress : {0.3, 1.7, 4.1}) {
      CHECK(c.project(c.pose_at(progress)).curvature == Approx(1.0).epsilon(0.01));
    }
    CHECK_THROWS_WITH(Route::from_waypoints(circle), Catch::Contains("does not fit"));
  }
  SECTION("refusals name the waypoint") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(Route::from_waypoints({W{{0.0, 0.0}}}),
                      Catch::Contains("Route.waypoints.size() = 1"));
    CHECK_THROWS_WITH(Route::from_waypoints({W{{0.0, 0.0}}, W{{nan, 0.0}}}),
                      Catch::Contains("Route.waypoints[1]") && Catch::Contains("finite"));
    CHECK_THROWS_WITH(Route::from_waypoints({W{{0.0, 0.0}}, W{{1.0, 0.0}}, W{{1.0, 0.0}}}),
                      Catch::Contains("Route.waypoints[2]") && Catch::Contains("repeats"));
    CHECK_THROWS_WITH(
        Route::from_waypoints({W{{0.0, 0.0}}, W{{1.0, 0.0}, -0.5}, W{{1.0, 1.0}}}),
        Catch::Contains("Route.waypoints[1] = (1, 0, -0.5)") && Catch::Contains(">= 0"));
    CHECK_THROWS_WITH(Route::from_waypoints({W{{0.0, 0.0}, 0.5}, W{{1.0, 0.0}}}),
                      Catch::Contains("Route.waypoints[0]") && Catch::Contains("end"));
    // 4 m sides: a 2.5 m radius takes 2.5 m of each side at each end.
    try {
      (void)Route::from_waypoints(
          {W{{0.0, 0.0}}, W{{4.0, 0.0}, 2.5}, W{{4.0, 4.0}, 2.5}, W{{0.0, 4.0}}});
      FAIL("a radius that does not fit was accepted");
    } catch (const RouteWaypointError& e) {
      CHECK(e.index() == 2);
      CHECK_THAT(e.cause(), Catch::Contains("does not fit") && Catch::Contains("5 m of the 4 m"));
    }
    CHECK_THROWS_WITH(Route::from_waypoints(
                          {W{{0.0, 0.0}, 0.5}, W{{4.0, 0.0}}, W{{4.0, 4.0}}, W{{0.0, 0.0}, 0.2}}),
                      Catch::Contains("Route.waypoints[3]") && Catch::Contains("first point"));
  }
}

TEST_CASE("Routes from pieces must be joined end to end") {
  CHECK_THROWS_WITH(Route::from_pieces({PathPiece::segment({0.0, 0.0}, {1.0, 0.0}),
                                        PathPiece::segment({1.0, 0.1}, {2.0, 0.0})},
                                       false),
                    Catch::Contains("Route.pieces[1].start") && Catch::Contains("piece 0 ends"));
  CHECK_THROWS_WITH(Route::from_pieces({PathPiece::segment({0.0, 0.0}, {1.0, 0.0})}, true),
                    Catch::Contains("Route.pieces[0].start"));
  CHECK_THROWS_AS(Route::from_pieces({}, false), InvalidParameter);
}

TEST_CASE("named_route lists the names when it does not know one") {
  for (const auto name : qrecover::route_names) {
    CHECK_NOTHROW(named_route(name));
  }
  CHECK_THROWS_WITH(
      named_route("circle"),
      Catch::Contains("'circle'") && Catch::Contains("line, square, rounded-square, figure-eight"));
}

TEST_CASE("A tracker refuses a window that is not a positive distance") {
  const Route line = named_route("line");
  CHECK_THROWS_WITH(RouteTracker(line, 0.0), Catch::Contains("RouteTracker.window_m = 0"));
  CHECK_THROWS_AS(RouteTracker(line, std::numeric_limits<double>::infinity()), InvalidParameter);
}
