#include <qrecover/concepts.hpp>
#include <qrecover/error.hpp>
#include <qrecover/state/observation.hpp>
#include <qrecover/state/state_encoder.hpp>
#include <qrecover/state/uniform_binner.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <limits>

using qrecover::AngleAndPreviousActionState;
using qrecover::AngleState;
using qrecover::deg_to_rad;
using qrecover::Dynamic;
using qrecover::EncodedState;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::Observation;
using qrecover::SeedBinner;

namespace {
Observation observe(double combined_degrees, std::size_t previous_action = 0) {
  Observation obs;
  obs.combined_angle = deg_to_rad(combined_degrees);
  obs.previous_action = previous_action;
  return obs;
}
}  // namespace

static_assert(AngleState<>::static_states == 10);
static_assert(AngleAndPreviousActionState<SeedBinner, 9>::static_states == 90);
static_assert(AngleAndPreviousActionState<>::static_states == Dynamic);

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::StateEncoder<AngleState<>>);
static_assert(qrecover::StateEncoder<AngleState<qrecover::UniformBinner<>>>);
static_assert(qrecover::StateEncoder<AngleAndPreviousActionState<SeedBinner, 9>>);
static_assert(qrecover::Binner<qrecover::UniformBinner<10>>);
#endif

TEST_CASE("Observation and EncodedState start at zero") {
  const Observation obs;
  CHECK(obs.combined_angle == 0.0);
  CHECK(obs.previous_action == 0);
  CHECK(obs.error.cross_track == 0.0);
  const EncodedState state;
  CHECK(state.state == 0);
  CHECK(state.angle_bin == 0);
}

TEST_CASE("AngleState defaults to the seed binner: the state is the angle bin") {
  const AngleState<> encoder;
  CHECK(encoder.state_count() == 10);
  CHECK(encoder.angle_bin_count() == 10);
  CHECK(encoder.binner().edges() == qrecover::seed_binner().edges());
  struct Case {
    double degrees;
    std::size_t bin;
  };
  for (const Case c : {Case{-25.0, 0}, Case{-20.0, 1}, Case{-0.0, 5}, Case{0.0, 5}, Case{19.999, 8},
                       Case{20.0, 9}}) {
    const EncodedState s = encoder.encode(observe(c.degrees, 7));
    INFO(c.degrees << " deg");
    CHECK(s.state == c.bin);
    CHECK(s.angle_bin == c.bin);
  }
}

TEST_CASE("AngleState with a uniform binner") {
  const AngleState<qrecover::UniformBinner<>> encoder(qrecover::UniformBinner<>(-1.0, 1.0, 4));
  CHECK(encoder.state_count() == 4);
  CHECK(encoder.encode(observe(qrecover::rad_to_deg(0.75))).state == 3);
  CHECK(encoder.encode(observe(qrecover::rad_to_deg(-0.75))).state == 0);
}

TEST_CASE("AngleState refuses a non-finite combined angle") {
  const AngleState<> encoder;
  Observation obs;
  obs.combined_angle = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(encoder.encode(obs), InvalidInput);
  obs.combined_angle = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(encoder.encode(obs), InvalidInput);
}

TEST_CASE("AngleAndPreviousActionState: state = angle bin * actions + previous action") {
  const AngleAndPreviousActionState<SeedBinner, 9> encoder(qrecover::seed_binner(), 9);
  CHECK(encoder.state_count() == 90);
  CHECK(encoder.angle_bin_count() == 10);
  const EncodedState centre = encoder.encode(observe(0.0, 4));
  CHECK(centre.state == 49);
  CHECK(centre.angle_bin == 5);
  const EncodedState left = encoder.encode(observe(-30.0, 8));
  CHECK(left.state == 8);
  CHECK(left.angle_bin == 0);
  const EncodedState right = encoder.encode(observe(20.0, 0));
  CHECK(right.state == 81);
  CHECK(right.angle_bin == 9);
  // The state splits back into the same pair.
  CHECK(encoder.binner().split(centre.state) == std::make_pair(std::size_t{5}, std::size_t{4}));
}

TEST_CASE("AngleAndPreviousActionState checks the action count and the previous action") {
  CHECK_THROWS_AS((AngleAndPreviousActionState<SeedBinner, 9>(qrecover::seed_binner(), 8)),
                  InvalidParameter);
  CHECK_THROWS_WITH((AngleAndPreviousActionState<>(qrecover::seed_binner(), 0)),
                    Catch::Contains("IndexDimension.count = 0"));
  const AngleAndPreviousActionState<> encoder(qrecover::seed_binner(), 5);
  CHECK(encoder.state_count() == 50);
  // 7 deg lies in bin 6, [5, 10).
  CHECK(encoder.encode(observe(7.0, 4)).state == 6 * 5 + 4);
  CHECK_THROWS_WITH(encoder.encode(observe(7.0, 5)), Catch::Contains("IndexDimension index = 5"));
  Observation bad = observe(0.0, 1);
  bad.combined_angle = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(encoder.encode(bad), InvalidInput);
}
