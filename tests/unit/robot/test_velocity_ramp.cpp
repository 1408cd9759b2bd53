#include <qrecover/robot/velocity_ramp.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

using qrecover::AccelerationLimits;
using qrecover::VelocityCommand;

namespace {

struct Piece {
  double v, w, h;
};

std::vector<Piece> pieces_of(const VelocityCommand& from, const VelocityCommand& to,
                             const AccelerationLimits& limits, double dt, double substep,
                             VelocityCommand* reached = nullptr) {
  std::vector<Piece> out;
  const VelocityCommand r =
      qrecover::drive_ramped(from, to, limits, dt, substep, [&](double v, double w, double h) {
        out.push_back({v, w, h});
      });
  if (reached != nullptr) {
    *reached = r;
  }
  return out;
}

}  // namespace

TEST_CASE("a ramp reaches its target at the limit and holds it") {
  const qrecover::Ramp r{1.0, -1.0, 5.0};
  CHECK(r.duration() == Approx(0.4));
  CHECK(r.value(0.1) == Approx(0.5));
  CHECK(r.value(1.0) == -1.0);
  CHECK(r.mean(0.0, 0.4) == Approx(0.0));   // symmetric about zero
  CHECK(r.mean(0.4, 0.6) == Approx(-1.0));  // held
  const qrecover::Ramp instant{1.0, -1.0, std::numeric_limits<double>::infinity()};
  CHECK(instant.duration() == 0.0);
  CHECK(instant.value(0.0) == -1.0);
}

TEST_CASE("a ramped interval is cut into pieces whose mean velocities integrate exactly") {
  const AccelerationLimits magni{1.1, 5.0};
  VelocityCommand reached;
  // The turn rate needs 0.2 s to go from -0.5 to 0.5; the speed 0.18 s from 0 to 0.2.
  const std::vector<Piece> p = pieces_of({0.0, -0.5}, {0.2, 0.5}, magni, 0.3, 0.01, &reached);
  REQUIRE(p.size() == 21);  // 20 pieces of 0.01 s while ramping, then the rest held
  double t = 0.0, distance = 0.0, turned = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    CHECK(p[i].h <= 0.01 + 1e-12);
  }
  for (const Piece& x : p) {
    t += x.h;
    distance += x.v * x.h;
    turned += x.w * x.h;
  }
  CHECK(t == Approx(0.3));
  CHECK(p.back().h == Approx(0.1));
  CHECK(p.back().v == 0.2);
  CHECK(p.back().w == 0.5);
  CHECK(turned == Approx(0.0 + 0.5 * 0.1));  // the ramp cancels, then 0.1 s at 0.5
  const double ramp_distance = 0.5 * 1.1 * (0.2 / 1.1) * (0.2 / 1.1);
  CHECK(distance == Approx(ramp_distance + 0.2 * (0.3 - 0.2 / 1.1)));
  CHECK(reached.linear == 0.2);
  CHECK(reached.angular == 0.5);

  SECTION("a period shorter than the ramp ends on the way") {
    const std::vector<Piece> q = pieces_of({0.2, -0.5}, {0.2, 0.5}, magni, 0.1, 0.01, &reached);
    CHECK(q.size() == 10);
    CHECK(reached.angular == Approx(0.0));
  }
  SECTION("one limit alone: the other component is at its target in every piece") {
    const AccelerationLimits linear_only{1.1, std::numeric_limits<double>::infinity()};
    const std::vector<Piece> q =
        pieces_of({0.0, -0.5}, {0.2, 0.5}, linear_only, 0.3, 0.01, &reached);
    REQUIRE(q.size() == 20);  // 0.18 s of ramp in 19 pieces, then the rest
    for (const Piece& x : q) {
      CHECK(x.w == 0.5);
    }
    CHECK(reached.angular == 0.5);
  }
  SECTION("without limits the whole interval is one piece at the target") {
    const std::vector<Piece> q =
        pieces_of({0.0, -0.5}, {0.2, 0.5}, AccelerationLimits{}, 0.2, 0.01, &reached);
    REQUIRE(q.size() == 1);
    CHECK(q[0].v == 0.2);
    CHECK(q[0].w == 0.5);
    CHECK(q[0].h == 0.2);
  }
}

TEST_CASE("acceleration limits are validated, naming the field") {
  CHECK_NOTHROW(AccelerationLimits{}.validate());
  CHECK_THROWS_WITH((AccelerationLimits{0.0, 5.0}.validate("TrainerParams.acceleration")),
                    Catch::Contains("TrainerParams.acceleration.linear_m_s2 = 0"));
  CHECK_THROWS_WITH((AccelerationLimits{1.0, std::nan("")}.validate()),
                    Catch::Contains("AccelerationLimits.angular_rad_s2 = nan"));
}
