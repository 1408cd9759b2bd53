#include <qrecover/error.hpp>
#include <qrecover/geometry/combined_angle.hpp>
#include <qrecover/geometry/path.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using qrecover::CombinedAngle;
using qrecover::InvalidParameter;
using qrecover::PathError;
using qrecover::pi;
using qrecover::Pose2D;
using qrecover::StraightLine;

// Sign convention: combined > 0 means the path lies to the robot's left, so it should turn
// counter-clockwise; cross_track > 0 means the robot is left of the path.

namespace {
constexpr double eps = 1e-12;

double combined(const Pose2D& pose, double lookahead = 0.5) {
  return CombinedAngle{lookahead}(StraightLine{}.project(pose));
}
}  // namespace

TEST_CASE("CombinedAngle defaults to the seed's 0.5 m lookahead") {
  CHECK(CombinedAngle{}.lookahead_m == 0.5);
  CHECK_NOTHROW(CombinedAngle{}.validate());
}

TEST_CASE("CombinedAngle on hand-made poses along +x") {
  SECTION("on the path and aligned: zero") { CHECK(combined({3.0, 0.0, 0.0}) == 0.0); }
  SECTION("robot 0.5 m left, aligned: path to the right, turn clockwise by 45 deg") {
    CHECK(combined({1.0, 0.5, 0.0}) == Approx(-pi / 4.0).margin(eps));
  }
  SECTION("robot 0.5 m right, aligned: path to the left, turn counter-clockwise by 45 deg") {
    CHECK(combined({1.0, -0.5, 0.0}) == Approx(pi / 4.0).margin(eps));
  }
  SECTION("on the path, turned 0.3 rad counter-clockwise: turn back clockwise") {
    CHECK(combined({0.0, 0.0, 0.3}) == Approx(-0.3).margin(eps));
  }
  SECTION("left and already pointing at the lookahead point: zero") {
    CHECK(combined({0.0, 0.5, -pi / 4.0}) == Approx(0.0).margin(eps));
  }
  SECTION("3-4-5 triangle: 0.3 m left, 0.4 m lookahead, turned 0.1 rad counter-clockwise") {
    // atan2(-0.3, 0.4) = -atan(3/4) = -0.6435011087932844
    CHECK(combined({2.0, 0.3, 0.1}, 0.4) == Approx(-0.6435011087932844 - 0.1).margin(eps));
  }
  SECTION("a longer lookahead weighs the offset less") {
    CHECK(std::fabs(combined({0.0, 0.5, 0.0}, 2.0)) < std::fabs(combined({0.0, 0.5, 0.0}, 0.5)));
    CHECK(combined({0.0, 0.5, 0.0}, 2.0) == Approx(std::atan2(-0.5, 2.0)).margin(eps));
  }
}

TEST_CASE("CombinedAngle on a path heading +y") {
  const StraightLine line({0.0, 0.0}, pi / 2.0);
  const CombinedAngle angle;
  // At x = +0.5 the robot is right of a path going +y: turn counter-clockwise.
  CHECK(angle(line.project({0.5, 1.0, pi / 2.0})) == Approx(pi / 4.0).margin(eps));
  // At x = -0.5, facing +x (clockwise of the path by 90 deg): turn counter-clockwise by 45.
  CHECK(angle(line.project({-0.5, 1.0, 0.0})) == Approx(-pi / 4.0 + pi / 2.0).margin(eps));
}

TEST_CASE("CombinedAngle is wrapped into [-pi, pi)") {
  // Facing backwards on the path: atan2(-0, 0.5) - (-pi) = pi, which wraps to -pi.
  CHECK(combined({0.0, 0.0, pi}) == -pi);
  // Facing backwards and slightly right: pi + atan2(0.1, 0.5) wraps to just above -pi.
  const double a = combined({0.0, -0.1, pi});
  CHECK(a == Approx(-pi + std::atan2(0.1, 0.5)).margin(eps));
  for (double yaw = -4.0 * pi; yaw <= 4.0 * pi; yaw += 0.1) {
    for (double y = -3.0; y <= 3.0; y += 0.25) {
      const double c = combined({0.0, y, yaw});
      CHECK((c >= -pi && c < pi));
    }
  }
}

TEST_CASE("Turning by the combined angle's sign brings a robot onto the path") {
  // A unicycle steered with omega = k * combined converges to the line: checks the sign end to
  // end (a flipped sign drives it away).
  const StraightLine line;
  const CombinedAngle angle;
  for (const double start_y : {-1.0, 1.0}) {
    Pose2D pose{0.0, start_y, 0.3};
    const double dt = 0.05;
    const double speed = 0.2;
    for (int step = 0; step < 1200; ++step) {
      const double omega = 1.5 * angle(line.project(pose));
      pose.x += speed * std::cos(pose.yaw) * dt;
      pose.y += speed * std::sin(pose.yaw) * dt;
      pose.yaw += omega * dt;
    }
    INFO("start y = " << start_y << ", end y = " << pose.y);
    CHECK(std::fabs(line.project(pose).cross_track) < 0.01);
    CHECK(std::fabs(line.project(pose).heading_error) < 0.01);
    CHECK(pose.x > 5.0);
  }
}

TEST_CASE("CombinedAngle::validate rejects a lookahead that is not positive and finite") {
  const double kNan = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  for (const double bad : {0.0, -0.0, -0.5, kNan, kInf, -kInf}) {
    INFO("lookahead = " << bad);
    CHECK_THROWS_AS(CombinedAngle{bad}.validate(), InvalidParameter);
    CHECK_THROWS_WITH(CombinedAngle{bad}.validate(), Catch::Contains("CombinedAngle.lookahead_m"));
  }
  CHECK_THROWS_WITH(CombinedAngle{-0.5}.validate(), Catch::Contains("-0.5"));
  CHECK_NOTHROW(CombinedAngle{1e-3}.validate());
}
