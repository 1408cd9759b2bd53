#include <qrecover/geometry/pose.hpp>

#include <catch2/catch.hpp>

#include <limits>

using qrecover::is_finite;
using qrecover::Point2D;
using qrecover::Pose2D;

TEST_CASE("Pose2D and Point2D default to the origin") {
  const Pose2D pose;
  CHECK(pose.x == 0.0);
  CHECK(pose.y == 0.0);
  CHECK(pose.yaw == 0.0);
  const Point2D point;
  CHECK(point.x == 0.0);
  CHECK(point.y == 0.0);
}

TEST_CASE("is_finite rejects any NaN or infinite coordinate") {
  const double kNan = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  CHECK(is_finite(Pose2D{1.0, -2.0, 3.0}));
  CHECK_FALSE(is_finite(Pose2D{kNan, 0.0, 0.0}));
  CHECK_FALSE(is_finite(Pose2D{0.0, kInf, 0.0}));
  CHECK_FALSE(is_finite(Pose2D{0.0, 0.0, -kInf}));
  CHECK(is_finite(Point2D{1e300, -1e300}));
  CHECK_FALSE(is_finite(Point2D{kNan, 0.0}));
  CHECK_FALSE(is_finite(Point2D{0.0, -kInf}));
}
