#include <qrecover/geometry/angles.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

using qrecover::deg_to_rad;
using qrecover::pi;
using qrecover::rad_to_deg;
using qrecover::two_pi;
using qrecover::wrap_angle;

namespace {
bool in_wrap_range(double a) { return a >= -pi && a < pi; }
}  // namespace

TEST_CASE("deg_to_rad and rad_to_deg convert exactly where they can") {
  static_assert(deg_to_rad(0.0) == 0.0, "usable in constant expressions");
  CHECK(deg_to_rad(0.0) == 0.0);
  CHECK(std::signbit(deg_to_rad(-0.0)));
  CHECK(deg_to_rad(180.0) == Approx(pi).margin(1e-15));
  CHECK(deg_to_rad(-90.0) == Approx(-pi / 2.0).margin(1e-15));
  CHECK(deg_to_rad(20.0) == Approx(0.3490658503988659).margin(1e-16));
  CHECK(rad_to_deg(pi) == Approx(180.0).margin(1e-12));
  CHECK(rad_to_deg(-pi / 4.0) == Approx(-45.0).margin(1e-12));
  for (double d = -720.0; d <= 720.0; d += 7.5) {
    CHECK(rad_to_deg(deg_to_rad(d)) == Approx(d).margin(1e-12));
  }
  // The same expression gives the same double, so seed edges and test values coincide.
  CHECK(deg_to_rad(-20.0) == -deg_to_rad(20.0));
}

TEST_CASE("wrap_angle maps pi and -pi to -pi: the range is [-pi, pi)") {
  CHECK(wrap_angle(pi) == -pi);
  CHECK(wrap_angle(-pi) == -pi);
  CHECK(wrap_angle(3.0 * pi) == -pi);
  CHECK(wrap_angle(-3.0 * pi) == -pi);
  CHECK(wrap_angle(5.0 * pi) == -pi);
  CHECK(wrap_angle(two_pi) == 0.0);
  CHECK(wrap_angle(-two_pi) == 0.0);
}

TEST_CASE("wrap_angle leaves in-range values untouched, bit for bit") {
  const double tiny = std::numeric_limits<double>::denorm_min();
  CHECK(wrap_angle(0.0) == 0.0);
  CHECK(std::signbit(wrap_angle(-0.0)));
  CHECK(wrap_angle(tiny) == tiny);
  CHECK(wrap_angle(-tiny) == -tiny);
  CHECK(wrap_angle(1e-300) == 1e-300);
  CHECK(wrap_angle(-1e-12) == -1e-12);
  const double below_pi = std::nextafter(pi, 0.0);
  CHECK(wrap_angle(below_pi) == below_pi);
  CHECK(wrap_angle(1.0) == 1.0);
  CHECK(wrap_angle(-3.0) == -3.0);
}

TEST_CASE("wrap_angle subtracts whole turns") {
  CHECK(wrap_angle(deg_to_rad(190.0)) == Approx(deg_to_rad(-170.0)).margin(1e-14));
  CHECK(wrap_angle(deg_to_rad(-190.0)) == Approx(deg_to_rad(170.0)).margin(1e-14));
  CHECK(wrap_angle(deg_to_rad(725.0)) == Approx(deg_to_rad(5.0)).margin(1e-13));
  CHECK(wrap_angle(two_pi + 1e-9) == Approx(1e-9).margin(1e-15));
  CHECK(wrap_angle(-two_pi - 1e-9) == Approx(-1e-9).margin(1e-15));
  // Just past -pi wraps to just below pi, never to pi itself.
  const double past_minus_pi = std::nextafter(-pi, -4.0);
  CHECK(wrap_angle(past_minus_pi) < pi);
  CHECK(wrap_angle(past_minus_pi) == Approx(pi).margin(1e-15));
}

TEST_CASE("wrap_angle stays in [-pi, pi) next to every odd multiple of pi") {
  // A floor-based wrap rounded -39*pi + ulp to just below -pi; every neighbour must stay inside.
  for (int k = -101; k <= 101; k += 2) {
    const double centre = k * pi;
    for (const double x : {centre, std::nextafter(centre, -1e300), std::nextafter(centre, 1e300)}) {
      const double w = wrap_angle(x);
      INFO("k = " << k << ", x = " << x << ", wrap = " << w);
      CHECK(in_wrap_range(w));
      // x - w is a whole number of turns.
      const double turns = (x - w) / two_pi;
      CHECK(turns == Approx(std::round(turns)).margin(1e-9));
    }
  }
  for (const double huge : {1e15, -1e15, 1e300, -1e300, std::numeric_limits<double>::max()}) {
    INFO("x = " << huge);
    CHECK(in_wrap_range(wrap_angle(huge)));
  }
}

TEST_CASE("wrap_angle keeps non-finite input non-finite") {
  CHECK(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  CHECK_FALSE(std::isfinite(wrap_angle(std::numeric_limits<double>::infinity())));
  CHECK_FALSE(std::isfinite(wrap_angle(-std::numeric_limits<double>::infinity())));
}
