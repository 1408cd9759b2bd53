// The software handicap and the Magni's limits (no ROS needed).
#include "qrecover_magni/command_shaping.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using qrecover::deg_to_rad;
using qrecover::VelocityCommand;
using namespace qrecover::magni;

TEST_CASE("command shaping: the handicap distorts motion but never moves a stopped robot") {
  Handicap h;
  h.bias_rad_s = deg_to_rad(-10.0);
  CHECK(apply_handicap(qrecover::stop_command, h) == qrecover::stop_command);
  const VelocityCommand biased = apply_handicap({0.2, 0.0}, h);
  CHECK(biased.linear == Approx(0.2));
  CHECK(biased.angular == Approx(deg_to_rad(-10.0)));

  Handicap weak_right;
  weak_right.motor_ratio = 0.9;  // right wheel 0.18 m/s, left 0.2 m/s when told straight
  const VelocityCommand curved = apply_handicap({0.2, 0.0}, weak_right);
  CHECK(curved.linear == Approx(0.19));
  CHECK(curved.angular == Approx((0.18 - 0.2) / 0.33));

  CHECK(apply_handicap({0.2, 0.5}, Handicap{}) == VelocityCommand{0.2, 0.5});
}

TEST_CASE("command shaping: commands are clamped to the Magni's limits; non-finite stops") {
  const VelocityLimits magni;
  CHECK(clamp_to_limits({5.0, -9.0}, magni) == VelocityCommand{1.0, -2.0});
  CHECK(clamp_to_limits({-0.3, 0.4}, magni) == VelocityCommand{-0.3, 0.4});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(clamp_to_limits({nan, 0.1}, magni) == qrecover::stop_command);
  CHECK(clamp_to_limits({0.1, std::numeric_limits<double>::infinity()}, magni) ==
        qrecover::stop_command);
  // The handicap cannot push a command past the limits.
  Handicap h;
  h.bias_rad_s = 1.5;
  CHECK(shape_command({0.2, 1.0}, h, magni).angular == Approx(2.0));
}

TEST_CASE("command shaping: bad handicaps and limits are named") {
  Handicap h;
  h.motor_ratio = 0.0;
  CHECK_THROWS_WITH(h.validate(), Catch::Contains("handicap_motor_ratio"));
  VelocityLimits l;
  l.max_angular_rad_s = -1.0;
  CHECK_THROWS_WITH(l.validate(), Catch::Contains("max_angular_rad_s"));
}
