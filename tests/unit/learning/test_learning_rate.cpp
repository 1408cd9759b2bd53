#include <qrecover/concepts.hpp>
#include <qrecover/learning/learning_rate.hpp>
#include <qrecover/random.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::ConstantRate;
using qrecover::EpisodeDecayRate;
using qrecover::InvalidParameter;
using qrecover::VisitCountRate;
using qrecover_test::message_of;

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_value = std::numeric_limits<double>::infinity();

template <class Rate>
std::string validation_message(const Rate& rate) {
  return message_of<InvalidParameter>([&] { rate.validate(); });
}

}  // namespace

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::LearningRate<ConstantRate>);
static_assert(qrecover::LearningRate<EpisodeDecayRate>);
static_assert(qrecover::LearningRate<VisitCountRate>);
static_assert(!qrecover::LearningRate<int>);
#endif

TEST_CASE("ConstantRate gives its value for every episode and visit count") {
  const ConstantRate rate{0.25};
  REQUIRE_NOTHROW(rate.validate());
  for (std::size_t episode : {0U, 1U, 7U, 1000U}) {
    for (std::uint64_t visits : {0U, 1U, 99U}) {
      CHECK(rate.alpha(episode, visits) == 0.25);
    }
  }
  CHECK_NOTHROW(ConstantRate{1.0}.validate());
}

TEST_CASE("ConstantRate rejects alpha outside (0, 1] and names it") {
  for (const double bad : {0.0, -0.1, 1.5, nan_value, inf_value}) {
    const std::string msg = validation_message(ConstantRate{bad});
    INFO(msg);
    CHECK_THAT(msg, Contains("ConstantRate.value") && Contains("(0, 1]"));
  }
  CHECK_THAT(validation_message(ConstantRate{1.5}), Contains("= 1.5"));
  CHECK_THAT(validation_message(ConstantRate{nan_value}), Contains("= nan"));
  CHECK_THAT(validation_message(ConstantRate{-0.1}), Contains("= -0.1"));
}

TEST_CASE("EpisodeDecayRate defaults: 0.5, 0.4, 0.3, 0.2, then 0.1 for ever") {
  const EpisodeDecayRate rate;
  REQUIRE_NOTHROW(rate.validate());
  const std::vector<double> expected{0.5, 0.4, 0.3, 0.2, 0.1, 0.1, 0.1};
  for (std::size_t e = 0; e < expected.size(); ++e) {
    INFO("episode " << e);
    CHECK(rate.alpha(e, 0) == Approx(expected[e]).margin(1e-12));
    CHECK(rate.alpha(e, 123) == rate.alpha(e, 0));  // visits do not matter
  }
  CHECK(rate.alpha(1'000'000, 0) == 0.1);  // exactly the floor, never below it
}

TEST_CASE("EpisodeDecayRate with a custom decrement and step") {
  EpisodeDecayRate rate;
  rate.start = 0.6;
  rate.end = 0.3;
  rate.decrement = 0.05;
  rate.every_episodes = 3;
  REQUIRE_NOTHROW(rate.validate());
  // episodes 0-2: 0.6, 3-5: 0.55, 6-8: 0.5, ... 18-20: 0.3, then stays at 0.3.
  for (std::size_t e = 0; e < 40; ++e) {
    INFO("episode " << e);
    const double expected = std::max(0.3, 0.6 - 0.05 * static_cast<double>(e / 3));
    CHECK(rate.alpha(e, 0) == Approx(expected).margin(1e-12));
  }
  CHECK(rate.alpha(2, 0) == Approx(0.6));
  CHECK(rate.alpha(3, 0) == Approx(0.55));
  CHECK(rate.alpha(17, 0) == Approx(0.35));
  CHECK(rate.alpha(18, 0) == Approx(0.3));
  CHECK(rate.alpha(100, 0) == 0.3);

  rate.decrement = 0.0;  // no decay at all
  CHECK(rate.alpha(0, 0) == 0.6);
  CHECK(rate.alpha(50, 0) == 0.6);
}

TEST_CASE("EpisodeDecayRate rejects bad parameters and names them") {
  const auto with = [](auto change) {
    EpisodeDecayRate r;
    change(r);
    return validation_message(r);
  };
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.start = 0.0; }),
             Contains("EpisodeDecayRate.start") && Contains("= 0"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.start = 1.2; }),
             Contains("EpisodeDecayRate.start") && Contains("1.2"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.start = nan_value; }),
             Contains("EpisodeDecayRate.start") && Contains("nan"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.end = 0.0; }),
             Contains("EpisodeDecayRate.end") && Contains("= 0"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.end = 0.7; }),
             Contains("EpisodeDecayRate.end") && Contains("0.7") && Contains("start"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.decrement = -0.1; }),
             Contains("EpisodeDecayRate.decrement") && Contains("-0.1"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.decrement = nan_value; }),
             Contains("EpisodeDecayRate.decrement") && Contains("nan"));
  CHECK_THAT(with([](EpisodeDecayRate& r) { r.every_episodes = 0; }),
             Contains("EpisodeDecayRate.every_episodes") && Contains("= 0"));
}

TEST_CASE("VisitCountRate is 1/(1+n)^omega, floored at alpha_min") {
  const VisitCountRate averaging{1.0, 0.0};
  REQUIRE_NOTHROW(averaging.validate());
  CHECK(averaging.alpha(0, 0) == 1.0);
  CHECK(averaging.alpha(0, 1) == 0.5);
  CHECK(averaging.alpha(0, 2) == Approx(1.0 / 3.0));
  CHECK(averaging.alpha(0, 3) == 0.25);
  CHECK(averaging.alpha(0, 99) == Approx(0.01));
  CHECK(averaging.alpha(42, 3) == averaging.alpha(0, 3));  // episodes do not matter

  const VisitCountRate slow{0.5, 0.0};
  REQUIRE_NOTHROW(slow.validate());
  CHECK(slow.alpha(0, 0) == 1.0);
  CHECK(slow.alpha(0, 3) == Approx(0.5));
  CHECK(slow.alpha(0, 8) == Approx(1.0 / 3.0));
  CHECK(slow.alpha(0, 15) == Approx(0.25));

  const VisitCountRate floored{1.0, 0.2};
  REQUIRE_NOTHROW(floored.validate());
  const std::vector<double> expected{1.0, 0.5, 1.0 / 3.0, 0.25, 0.2, 0.2, 0.2};
  for (std::size_t n = 0; n < expected.size(); ++n) {
    INFO("visits " << n);
    CHECK(floored.alpha(0, n) == Approx(expected[n]));
  }
  CHECK(floored.alpha(0, std::numeric_limits<std::uint64_t>::max()) == 0.2);
}

TEST_CASE("VisitCountRate rejects bad parameters and names them") {
  for (const double omega : {0.0, -1.0, 1.5, nan_value, inf_value}) {
    const std::string msg = validation_message(VisitCountRate{omega, 0.0});
    INFO(msg);
    CHECK_THAT(msg, Contains("VisitCountRate.omega"));
  }
  CHECK_THAT(validation_message(VisitCountRate{0.0, 0.0}), Contains("omega = 0"));
  CHECK_THAT(validation_message(VisitCountRate{-1.0, 0.0}), Contains("omega = -1"));
  for (const double alpha_min : {-0.1, 1.5, nan_value}) {
    const std::string msg = validation_message(VisitCountRate{1.0, alpha_min});
    INFO(msg);
    CHECK_THAT(msg, Contains("VisitCountRate.alpha_min"));
  }
  CHECK_THAT(validation_message(VisitCountRate{1.0, -0.1}), Contains("alpha_min = -0.1"));
}

TEST_CASE("property: every schedule stays in (0, 1] and never increases") {
  qrecover::Rng rng(2024);
  for (int trial = 0; trial < 200; ++trial) {
    EpisodeDecayRate decay;
    decay.start = 0.05 + 0.95 * qrecover::uniform01(rng);
    decay.end = decay.start * (0.01 + 0.99 * qrecover::uniform01(rng));
    decay.decrement = 0.2 * qrecover::uniform01(rng);
    decay.every_episodes = 1 + qrecover::uniform_index(rng, 5);
    REQUIRE_NOTHROW(decay.validate());

    VisitCountRate visit;
    visit.omega = 0.01 + 0.99 * qrecover::uniform01(rng);
    visit.alpha_min = 0.5 * qrecover::uniform01(rng);
    REQUIRE_NOTHROW(visit.validate());

    const ConstantRate constant{0.01 + 0.99 * qrecover::uniform01(rng)};
    REQUIRE_NOTHROW(constant.validate());

    for (std::size_t k = 0; k < 300; ++k) {
      const std::uint64_t n = k;
      INFO("trial " << trial << " k " << k);
      for (const double a : {decay.alpha(k, n), visit.alpha(k, n), constant.alpha(k, n)}) {
        REQUIRE(a > 0.0);
        REQUIRE(a <= 1.0);
      }
      // in the episode count and in the visit count
      REQUIRE(decay.alpha(k + 1, n) <= decay.alpha(k, n));
      REQUIRE(visit.alpha(k, n + 1) <= visit.alpha(k, n));
      REQUIRE(visit.alpha(k + 1, n) == visit.alpha(k, n));
      REQUIRE(constant.alpha(k + 1, n + 1) == constant.alpha(k, n));
    }
  }
}
