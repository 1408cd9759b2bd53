#include <qrecover/concepts.hpp>
#include <qrecover/error.hpp>
#include <qrecover/geometry/path.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::InvalidParameter;
using qrecover::PathError;
using qrecover::pi;
using qrecover::Point2D;
using qrecover::Polyline;
using qrecover::Pose2D;
using qrecover::StraightLine;

namespace {
constexpr double eps = 1e-12;
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

void check_error(const PathError& e, double cross_track, double heading_error, double path_heading,
                 double progress) {
  CHECK(e.cross_track == Approx(cross_track).margin(eps));
  CHECK(e.heading_error == Approx(heading_error).margin(eps));
  CHECK(e.path_heading == Approx(path_heading).margin(eps));
  CHECK(e.progress == Approx(progress).margin(eps));
}
}  // namespace

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::Path<StraightLine>);
static_assert(qrecover::Path<Polyline>);
#endif

TEST_CASE("StraightLine along +x: cross-track > 0 means the robot is left of the path") {
  const StraightLine line;  // origin (0, 0), heading 0
  SECTION("left, turned counter-clockwise") {
    check_error(line.project({2.0, 0.3, 0.1}), 0.3, 0.1, 0.0, 2.0);
  }
  SECTION("right, turned clockwise") {
    check_error(line.project({2.0, -0.3, -0.1}), -0.3, -0.1, 0.0, 2.0);
  }
  SECTION("on the path") { check_error(line.project({5.0, 0.0, 0.0}), 0.0, 0.0, 0.0, 5.0); }
  SECTION("before the start the progress is negative") {
    check_error(line.project({-1.5, 0.2, 0.0}), 0.2, 0.0, 0.0, -1.5);
  }
  CHECK(std::isinf(StraightLine::length()));
}

TEST_CASE("StraightLine with an arbitrary origin and heading") {
  SECTION("heading +y: left of the path is -x") {
    const StraightLine line({1.0, 1.0}, pi / 2.0);
    check_error(line.project({0.5, 3.0, pi / 2.0 + 0.2}), 0.5, 0.2, pi / 2.0, 2.0);
    check_error(line.project({1.5, 0.0, pi / 2.0}), -0.5, 0.0, pi / 2.0, -1.0);
  }
  SECTION("heading 45 degrees") {
    const StraightLine line({0.0, 0.0}, pi / 4.0);
    const double h = std::sqrt(0.5);
    check_error(line.project({1.0, 0.0, 0.0}), -h, -pi / 4.0, pi / 4.0, h);
    check_error(line.project({0.0, 1.0, pi / 2.0}), h, pi / 4.0, pi / 4.0, h);
  }
  SECTION("heading pi is stored as -pi; heading error wraps across the seam") {
    const StraightLine line({0.0, 0.0}, pi);
    CHECK(line.heading() == -pi);
    // Facing -x, the robot at y = -1 is on the path's left.
    check_error(line.project({-2.0, -1.0, pi - 0.1}), 1.0, -0.1, -pi, 2.0);
    check_error(line.project({-2.0, 1.0, -pi + 0.1}), -1.0, 0.1, -pi, 2.0);
  }
  SECTION("heading error across the seam: path at 179 deg, robot at -179 deg is +2 deg") {
    const StraightLine line({0.0, 0.0}, deg_to_rad(179.0));
    CHECK(line.project({0.0, 0.0, deg_to_rad(-179.0)}).heading_error ==
          Approx(deg_to_rad(2.0)).margin(eps));
  }
  SECTION("heading 3*pi wraps to -pi") {
    CHECK(StraightLine({0.0, 0.0}, 3.0 * pi).heading() == -pi);
  }
}

TEST_CASE("StraightLine::from_pose starts at the pose along its yaw") {
  const StraightLine line = StraightLine::from_pose({1.0, 2.0, 0.3});
  CHECK(line.origin().x == 1.0);
  CHECK(line.origin().y == 2.0);
  CHECK(line.heading() == 0.3);
  check_error(line.project({1.0, 2.0, 0.3}), 0.0, 0.0, 0.3, 0.0);
  const double c = std::cos(0.3);
  const double s = std::sin(0.3);
  // One metre ahead and half a metre to the left of the start pose.
  check_error(line.project({1.0 + c - 0.5 * s, 2.0 + s + 0.5 * c, 0.3}), 0.5, 0.0, 0.3, 1.0);
}

TEST_CASE("StraightLine rejects non-finite parameters, naming them") {
  CHECK_THROWS_AS(StraightLine({kNan, 0.0}, 0.0), InvalidParameter);
  CHECK_THROWS_WITH(StraightLine({0.0, kInf}, 0.0), Catch::Contains("StraightLine.origin"));
  CHECK_THROWS_WITH(StraightLine({0.0, 0.0}, kNan), Catch::Contains("StraightLine.heading"));
  CHECK_THROWS_WITH(StraightLine({0.0, 0.0}, -kInf),
                    Catch::Contains("StraightLine.heading") && Catch::Contains("-inf"));
  CHECK_THROWS_AS(StraightLine::from_pose({0.0, 0.0, kNan}), InvalidParameter);
}

TEST_CASE("Polyline with a left turn: (0,0) -> (2,0) -> (2,2)") {
  const Polyline path({{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}});
  CHECK(path.length() == Approx(4.0));
  REQUIRE(path.waypoints().size() == 3);

  SECTION("first segment, both sides") {
    check_error(path.project({1.0, 0.5, 0.0}), 0.5, 0.0, 0.0, 1.0);
    check_error(path.project({1.0, -0.5, 0.1}), -0.5, 0.1, 0.0, 1.0);
  }
  SECTION("second segment, both sides") {
    check_error(path.project({2.5, 1.5, pi / 2.0}), -0.5, 0.0, pi / 2.0, 3.5);
    check_error(path.project({1.8, 1.5, pi / 2.0 + 0.2}), 0.2, 0.2, pi / 2.0, 3.5);
  }
  SECTION("inside the corner the closer segment wins") {
    // 1.0 from the first segment, 0.5 from the second.
    check_error(path.project({1.5, 1.0, 0.0}), 0.5, -pi / 2.0, pi / 2.0, 3.0);
    // 0.3 from the first segment, 0.6 from the second.
    check_error(path.project({1.4, 0.3, 0.0}), 0.3, 0.0, 0.0, 1.4);
  }
  SECTION("outside the corner the vertex is closest and the robot is on the right") {
    const PathError e = path.project({3.0, -1.0, 0.0});
    CHECK(e.cross_track == Approx(-std::sqrt(2.0)).margin(eps));
    CHECK(e.progress == Approx(2.0).margin(eps));
    const bool heading_of_a_corner_segment =
        std::fabs(e.path_heading) < eps || std::fabs(e.path_heading - pi / 2.0) < eps;
    CHECK(heading_of_a_corner_segment);
    const PathError e2 = path.project({2.5, -0.4, 0.0});
    CHECK(e2.cross_track == Approx(-std::hypot(0.5, 0.4)).margin(eps));
    CHECK(e2.progress == Approx(2.0).margin(eps));
  }
  SECTION("before the start the first segment extends backwards") {
    check_error(path.project({-1.0, 0.2, 0.0}), 0.2, 0.0, 0.0, -1.0);
  }
  SECTION("after the end the last segment extends forwards") {
    check_error(path.project({2.1, 3.0, pi / 2.0}), -0.1, 0.0, pi / 2.0, 5.0);
  }
}

TEST_CASE("Polyline with a right turn: (0,0) -> (2,0) -> (2,-2)") {
  const Polyline path({{0.0, 0.0}, {2.0, 0.0}, {2.0, -2.0}});
  // Inside the corner lies on the right.
  check_error(path.project({1.5, -1.0, -pi / 2.0}), -0.5, 0.0, -pi / 2.0, 3.0);
  // Outside the corner lies on the left.
  const PathError e = path.project({3.0, 1.0, 0.0});
  CHECK(e.cross_track == Approx(std::sqrt(2.0)).margin(eps));
  CHECK(e.progress == Approx(2.0).margin(eps));
}

TEST_CASE("Polyline picks the closest segment, not the first or the nearest waypoint") {
  // A U: out along y = 0, up, back along y = 2 (heading -x, stored as -pi).
  const Polyline path({{0.0, 0.0}, {4.0, 0.0}, {4.0, 2.0}, {0.0, 2.0}});
  CHECK(path.length() == Approx(10.0));
  // 1.2 from the first leg, 0.8 from the return leg: facing -x, y < 2 is on the left.
  check_error(path.project({1.0, 1.2, pi}), 0.8, 0.0, -pi, 9.0);
  check_error(path.project({1.0, 0.9, 0.0}), 0.9, 0.0, 0.0, 1.0);
  // Beyond the end of the return leg.
  check_error(path.project({-0.5, 2.1, pi}), -0.1, 0.0, -pi, 10.5);
}

TEST_CASE("A one-segment Polyline agrees with the StraightLine through it") {
  const Point2D origin{0.7, -1.3};
  const double heading = deg_to_rad(-35.0);
  const StraightLine line(origin, heading);
  const Polyline polyline(
      {origin, {origin.x + 3.0 * std::cos(heading), origin.y + 3.0 * std::sin(heading)}});
  CHECK(polyline.length() == Approx(3.0));
  for (double x = -3.0; x <= 5.0; x += 0.7) {
    for (double y = -4.0; y <= 3.0; y += 0.9) {
      const Pose2D pose{x, y, 0.25 * x - y};
      const PathError a = line.project(pose);
      const PathError b = polyline.project(pose);
      INFO("pose (" << x << ", " << y << ")");
      CHECK(b.cross_track == Approx(a.cross_track).margin(1e-9));
      CHECK(b.progress == Approx(a.progress).margin(1e-9));
      CHECK(b.heading_error == Approx(a.heading_error).margin(1e-9));
      CHECK(b.path_heading == Approx(a.path_heading).margin(1e-12));
    }
  }
}

TEST_CASE("Polyline rejects bad waypoints, naming the index") {
  CHECK_THROWS_AS(Polyline(std::vector<Point2D>{}), InvalidParameter);
  CHECK_THROWS_WITH(Polyline({{0.0, 0.0}}),
                    Catch::Contains("Polyline.waypoints.size()") && Catch::Contains("= 1"));
  CHECK_THROWS_WITH(Polyline({{0.0, 0.0}, {kNan, 1.0}}), Catch::Contains("Polyline.waypoints[1]"));
  CHECK_THROWS_WITH(Polyline({{0.0, 0.0}, {1.0, 0.0}, {1.0, kInf}}),
                    Catch::Contains("Polyline.waypoints[2]") && Catch::Contains("finite"));
  CHECK_THROWS_WITH(Polyline({{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}}),
                    Catch::Contains("Polyline.waypoints[2]") && Catch::Contains("repeats"));
  CHECK_THROWS_WITH(Polyline({{kNan, 0.0}, {1.0, 0.0}}), Catch::Contains("Polyline.waypoints[0]"));
}

TEST_CASE("Straight paths report curvature 0") {
  CHECK(StraightLine({1.0, 2.0}, 0.3).project({4.0, -1.0, 2.0}).curvature == 0.0);
  const Polyline path({{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}});
  for (const Pose2D pose : {Pose2D{1.0, 0.3, 0.0}, Pose2D{2.5, 1.0, 1.0}, Pose2D{3.0, -1.0, 0.0}}) {
    CHECK(path.project(pose).curvature == 0.0);
  }
}
