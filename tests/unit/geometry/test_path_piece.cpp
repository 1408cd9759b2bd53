// Segments and arcs: each projection checked against the closest of many points of the piece
// written out from its centre and radius, not through the piece's own formulas.
#include <qrecover/concepts.hpp>
#include <qrecover/error.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/path_piece.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using qrecover::InvalidParameter;
using qrecover::PathError;
using qrecover::PathPiece;
using qrecover::pi;
using qrecover::Pose2D;
using qrecover::wrap_angle;

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::Path<PathPiece>);
#endif

namespace {
constexpr double eps = 1e-12;

/// The closest of 200001 points of the circle arc around (cx, cy) from angle a0 turning `turn`
/// (> 0: counter-clockwise): its distance, arc length and the travel direction there.
struct Brute {
  double distance, s, heading, lateral;
};
Brute brute_arc(const Pose2D& p, double cx, double cy, double radius, double a0, double turn) {
  Brute best{std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0};
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + turn * i / n;
    const double x = cx + radius * std::cos(a);
    const double y = cy + radius * std::sin(a);
    const double d = std::hypot(p.x - x, p.y - y);
    if (d < best.distance) {
      const double heading = a + (turn > 0.0 ? pi / 2.0 : -pi / 2.0);
      const double lateral = std::cos(heading) * (p.y - y) - std::sin(heading) * (p.x - x);
      best = {d, std::fabs(turn) * radius * i / n, wrap_angle(heading), lateral};
    }
  }
  return best;
}

void check_against_brute(const PathPiece& piece, const Pose2D& p, const Brute& b) {
  const PathError e = piece.project(p);
  CHECK(std::fabs(e.cross_track) == Approx(b.distance).margin(1e-7));
  CHECK((e.cross_track > 0.0) == (b.lateral > 0.0));
  CHECK(e.progress == Approx(b.s).margin(1e-4));
  CHECK(std::fabs(wrap_angle(e.path_heading - b.heading)) < 1e-4);
  CHECK(e.heading_error == Approx(wrap_angle(p.yaw - e.path_heading)).margin(eps));
}
}  // namespace

TEST_CASE("A segment projects like the line through it between its ends") {
  const PathPiece seg = PathPiece::segment({1.0, 1.0}, {1.0, 3.0});  // heading +y
  CHECK(seg.length() == Approx(2.0));
  CHECK(seg.curvature() == 0.0);
  CHECK_FALSE(seg.is_arc());
  const PathError e = seg.project({0.5, 2.0, pi / 2.0 + 0.2});
  CHECK(e.cross_track == Approx(0.5));  // -x is left of +y
  CHECK(e.heading_error == Approx(0.2));
  CHECK(e.path_heading == Approx(pi / 2.0));
  CHECK(e.progress == Approx(1.0));
  CHECK(e.curvature == 0.0);
  SECTION("past an end: the distance to the end, signed by the side") {
    const PathError after = seg.project({1.3, 3.4, 0.0});
    CHECK(after.cross_track == Approx(-0.5));  // right of the path, 0.5 m from (1, 3)
    CHECK(after.progress == Approx(2.0));
    const PathError before = seg.project({0.7, 0.6, 0.0});
    CHECK(before.cross_track == Approx(0.5));
    CHECK(before.progress == Approx(0.0));
  }
  SECTION("extended before its start it is the line") {
    const auto p = seg.closest({0.7, 0.6, 0.0}, 0.0, 2.0, true, false);
    CHECK(p.error.cross_track == Approx(0.3));
    CHECK(p.error.progress == Approx(-0.4));
    CHECK(p.distance_sq == Approx(0.09));
  }
}

TEST_CASE("A left arc: the closest point, the side and the curvature") {
  // From (1, 0) heading +y, radius 1, a quarter turn left: centre (0, 0), to (0, 1).
  const PathPiece arc = PathPiece::arc({1.0, 0.0, pi / 2.0}, 1.0, pi / 2.0);
  CHECK(arc.is_arc());
  CHECK(arc.length() == Approx(pi / 2.0));
  CHECK(arc.curvature() == Approx(1.0));
  CHECK(arc.centre().x == Approx(0.0).margin(eps));
  CHECK(arc.centre().y == Approx(0.0).margin(eps));
  const Pose2D end = arc.end();
  CHECK(end.x == Approx(0.0).margin(eps));
  CHECK(end.y == Approx(1.0));
  CHECK(std::fabs(wrap_angle(end.yaw - pi)) < eps);

  SECTION("inside the circle is left of a left turn") {
    const double a = pi / 6.0;
    const PathError e = arc.project({0.8 * std::cos(a), 0.8 * std::sin(a), a + pi / 2.0 + 0.1});
    CHECK(e.cross_track == Approx(0.2));
    CHECK(e.progress == Approx(a));
    CHECK(e.path_heading == Approx(a + pi / 2.0));
    CHECK(e.heading_error == Approx(0.1));
    CHECK(e.curvature == Approx(1.0));
  }
  SECTION("against the closest of many points of the arc") {
    for (const Pose2D p :
         {Pose2D{1.5, 0.5, 0.3}, Pose2D{0.2, 0.3, -1.0}, Pose2D{-0.5, 1.2, 2.0},
          Pose2D{1.2, -0.4, 1.0}, Pose2D{-0.3, -0.2, 0.0}, Pose2D{0.9, 0.95, 3.0}}) {
      CAPTURE(p.x, p.y);
      check_against_brute(arc, p, brute_arc(p, 0.0, 0.0, 1.0, 0.0, pi / 2.0));
    }
  }
}

TEST_CASE("A right arc: outside the circle is left of a right turn") {
  // From (0, 1) heading +x, radius 1, a quarter turn right: centre (0, 0), to (1, 0).
  const PathPiece arc = PathPiece::arc({0.0, 1.0, 0.0}, 1.0, -pi / 2.0);
  CHECK(arc.curvature() == Approx(-1.0));
  const double a = pi / 3.0;
  const PathError e = arc.project({1.1 * std::cos(a), 1.1 * std::sin(a), a - pi / 2.0});
  CHECK(e.cross_track == Approx(0.1));
  CHECK(e.progress == Approx(pi / 2.0 - a));
  CHECK(e.path_heading == Approx(a - pi / 2.0));
  CHECK(e.heading_error == Approx(0.0).margin(eps));
  CHECK(e.curvature == Approx(-1.0));
  for (const Pose2D p : {Pose2D{0.5, 0.5, 0.0}, Pose2D{1.3, 0.8, 0.0}, Pose2D{-0.6, 0.9, 0.0},
                         Pose2D{1.1, -0.7, 0.0}, Pose2D{0.4, -0.1, 0.0}}) {
    CAPTURE(p.x, p.y);
    check_against_brute(arc, p, brute_arc(p, 0.0, 0.0, 1.0, pi / 2.0, -pi / 2.0));
  }
}

TEST_CASE("A part of an arc: the closest point of [from, to] only") {
  // A full left circle of radius 2 around (0, 2), starting at the origin heading +x.
  const PathPiece circle = PathPiece::arc({0.0, 0.0, 0.0}, 2.0, 2.0 * pi);
  const Pose2D p{0.0, 0.1, 0.0};  // near the start (= the end)
  CHECK(circle.project(p).cross_track == Approx(0.1));
  // The last metre only: the closest point is its end, the origin again.
  const double length = circle.length();
  const auto last = circle.closest(p, length - 1.0, length, false, false);
  CHECK(last.error.progress == Approx(length));
  CHECK(last.distance_sq == Approx(0.01));
  // From 1 m to 2 m: the closest point is at 1 m (the nearer end, going back).
  const auto middle = circle.closest(p, 1.0, 2.0, false, false);
  CHECK(middle.error.progress == Approx(1.0));
  const double bx = 2.0 * std::sin(0.5);
  const double by = 2.0 - 2.0 * std::cos(0.5);
  CHECK(std::sqrt(middle.distance_sq) == Approx(std::hypot(bx, by - 0.1)));
}

TEST_CASE("An arc extended after its end continues along its end tangent") {
  const PathPiece arc = PathPiece::arc({1.0, 0.0, pi / 2.0}, 1.0, pi / 2.0);
  const auto p = arc.closest({-0.5, 1.2, pi}, 0.0, arc.length(), false, true);
  CHECK(p.error.progress == Approx(pi / 2.0 + 0.5));
  CHECK(p.error.cross_track == Approx(-0.2));  // heading -x: +y is right
  CHECK(p.error.curvature == 0.0);
  CHECK(p.error.heading_error == Approx(0.0).margin(eps));
}

TEST_CASE("Pieces refuse what is not a segment or an arc, naming the parameter") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(PathPiece::segment({1.0, 1.0}, {1.0, 1.0}),
                    Catch::Contains("PathPiece.segment") && Catch::Contains("must differ"));
  CHECK_THROWS_AS(PathPiece::segment({nan, 1.0}, {1.0, 1.0}), InvalidParameter);
  CHECK_THROWS_WITH(PathPiece::arc({0.0, 0.0, 0.0}, 0.0, 1.0),
                    Catch::Contains("PathPiece.arc.radius = 0"));
  CHECK_THROWS_WITH(PathPiece::arc({0.0, 0.0, 0.0}, 1.0, 0.0),
                    Catch::Contains("PathPiece.arc.sweep = 0"));
  CHECK_THROWS_WITH(PathPiece::arc({0.0, 0.0, 0.0}, 1.0, 7.0),
                    Catch::Contains("PathPiece.arc.sweep = 7"));
  CHECK_THROWS_WITH(PathPiece::arc({0.0, nan, 0.0}, 1.0, 1.0),
                    Catch::Contains("PathPiece.arc.start"));
}
