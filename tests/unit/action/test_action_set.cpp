#include <qrecover/action/action_set.hpp>
#include <qrecover/error.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cstddef>
#include <limits>
#include <vector>

using qrecover::ActionSet;
using qrecover::deg_to_rad;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::SeedActionSet;
using qrecover::VelocityCommand;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
}  // namespace

static_assert(SeedActionSet::static_actions == 9);
static_assert(ActionSet<>::static_actions == qrecover::Dynamic);

TEST_CASE("The seed's 9 actions, in rad/s at a fixed forward speed") {
  const SeedActionSet actions = qrecover::seed_actions(0.2);
  REQUIRE(actions.size() == 9);
  const double degrees[9] = {-50, -25, -15, -5, 0, 5, 15, 25, 50};
  for (std::size_t i = 0; i < 9; ++i) {
    INFO("action " << i);
    CHECK(actions[i].linear == 0.2);
    CHECK(actions[i].angular == deg_to_rad(degrees[i]));
    CHECK(actions.at(i) == actions[i]);
  }
  // Spot values by hand: 50 deg/s = 0.872664... rad/s, 5 deg/s = 0.0872664... rad/s.
  CHECK(actions[0].angular == Approx(-0.8726646259971648).margin(1e-15));
  CHECK(actions[5].angular == Approx(0.08726646259971647).margin(1e-15));
  CHECK(actions[4].angular == 0.0);
  CHECK(actions.most_clockwise() == 0);
  CHECK(actions.most_counter_clockwise() == 8);
  CHECK(actions.neutral() == 4);
  CHECK(qrecover::seed_actions()[0].linear == 0.2);
  CHECK(qrecover::seed_actions(0.35)[7].linear == 0.35);
}

TEST_CASE("A dynamic set built from the seed's rates matches the fixed one") {
  const std::vector<double> rates(qrecover::seed_turn_rates_deg_s.begin(),
                                  qrecover::seed_turn_rates_deg_s.end());
  const ActionSet<> dynamic = ActionSet<>::from_angular_deg(rates, 0.2);
  const SeedActionSet fixed = qrecover::seed_actions(0.2);
  REQUIRE(dynamic.size() == fixed.size());
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    CHECK(dynamic[i] == fixed[i]);
  }
  CHECK(dynamic.most_clockwise() == fixed.most_clockwise());
  CHECK(dynamic.most_counter_clockwise() == fixed.most_counter_clockwise());
  CHECK(dynamic.neutral() == fixed.neutral());
}

TEST_CASE("Extreme and neutral indices follow the turn rates, not the order") {
  const ActionSet<> shuffled =
      ActionSet<>::from_angular_deg(std::vector<double>{5, -50, 0, 50, -5}, 0.1);
  CHECK(shuffled.most_clockwise() == 1);
  CHECK(shuffled.most_counter_clockwise() == 3);
  CHECK(shuffled.neutral() == 2);

  // Without a zero rate, the first of the rates closest to zero is neutral.
  const ActionSet<3> no_zero{
      {0.1, deg_to_rad(15.0)}, {0.1, deg_to_rad(-5.0)}, {0.1, deg_to_rad(5.0)}};
  CHECK(no_zero.neutral() == 1);
  CHECK(no_zero.most_clockwise() == 1);
  CHECK(no_zero.most_counter_clockwise() == 0);

  const ActionSet<1> single{{0.2, 0.3}};
  CHECK(single.most_clockwise() == 0);
  CHECK(single.most_counter_clockwise() == 0);
  CHECK(single.neutral() == 0);

  // All turning the same way: the least clockwise is the most counter-clockwise.
  const ActionSet<> all_clockwise{{0.2, -0.5}, {0.2, -0.1}, {0.2, -0.9}};
  CHECK(all_clockwise.most_clockwise() == 2);
  CHECK(all_clockwise.most_counter_clockwise() == 1);
  CHECK(all_clockwise.neutral() == 1);
}

TEST_CASE("at() checks the index; commands() exposes the storage") {
  const SeedActionSet actions = qrecover::seed_actions();
  CHECK_THROWS_AS(actions.at(9), InvalidInput);
  CHECK_THROWS_WITH(actions.at(9), Catch::Contains("action index = 9") && Catch::Contains("< 9"));
  CHECK(actions.commands().size() == 9);
  CHECK(actions.commands()[8] == actions[8]);
}

TEST_CASE("VelocityCommand equality and the stop command") {
  CHECK(VelocityCommand{0.2, 0.1} == VelocityCommand{0.2, 0.1});
  CHECK(VelocityCommand{0.2, 0.1} != VelocityCommand{0.2, -0.1});
  CHECK(VelocityCommand{0.3, 0.1} != VelocityCommand{0.2, 0.1});
  CHECK(qrecover::stop_command == VelocityCommand{0.0, 0.0});
  const VelocityCommand defaulted;
  CHECK(defaulted == qrecover::stop_command);
}

TEST_CASE("Empty action sets are rejected, naming the parameter") {
  CHECK_THROWS_AS(ActionSet<>{}, InvalidParameter);
  CHECK_THROWS_WITH(ActionSet<>{}, Catch::Contains("ActionSet.size() = 0"));
  CHECK_THROWS_WITH(ActionSet<>(std::vector<VelocityCommand>{}),
                    Catch::Contains("ActionSet.size() = 0"));
  CHECK_THROWS_WITH(ActionSet<>::from_angular_deg(std::vector<double>{}, 0.2),
                    Catch::Contains("ActionSet.size() = 0"));
}

TEST_CASE("Wrong-size action sets are rejected, naming the parameter") {
  CHECK_THROWS_AS((ActionSet<3>{{0.1, 0.0}, {0.1, 0.5}}), InvalidParameter);
  CHECK_THROWS_WITH((ActionSet<3>{{0.1, 0.0}, {0.1, 0.5}}),
                    Catch::Contains("ActionSet.size() = 2") && Catch::Contains("must be 3"));
  CHECK_THROWS_WITH((ActionSet<2>{{0.1, 0.0}, {0.1, 0.5}, {0.1, -0.5}}),
                    Catch::Contains("ActionSet.size() = 3"));
  CHECK_THROWS_WITH(ActionSet<3>::from_angular_deg(std::vector<double>{1.0, 2.0}, 0.1),
                    Catch::Contains("ActionSet.angular_deg_s.size() = 2"));
  CHECK_THROWS_WITH(SeedActionSet::from_angular_deg(std::array<double, 3>{1.0, 2.0, 3.0}, 0.1),
                    Catch::Contains("must be 9"));
}

TEST_CASE("Non-finite commands are rejected, naming the action and field") {
  CHECK_THROWS_AS((ActionSet<>{{0.2, 0.0}, {kNan, 0.1}}), InvalidParameter);
  CHECK_THROWS_WITH((ActionSet<>{{0.2, 0.0}, {kNan, 0.1}}),
                    Catch::Contains("ActionSet[1].linear = nan"));
  CHECK_THROWS_WITH((ActionSet<3>{{0.2, 0.0}, {0.2, 0.1}, {0.2, kInf}}),
                    Catch::Contains("ActionSet[2].angular = inf"));
  CHECK_THROWS_WITH(qrecover::seed_actions(kNan), Catch::Contains("ActionSet[0].linear = nan"));
  CHECK_THROWS_WITH(ActionSet<>::from_angular_deg(std::vector<double>{0.0, -kInf}, 0.2),
                    Catch::Contains("ActionSet[1].angular = -inf"));
}
