#include <qrecover/concepts.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/learning/reward.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

using Catch::Matchers::Contains;
using qrecover::CentredBinReward;
using qrecover::CombinedAngleReward;
using qrecover::deg_to_rad;
using qrecover::RewardInput;

namespace {

RewardInput in_bin(std::size_t bin, std::size_t bins) {
  RewardInput in;
  in.next_state = {bin, bin};
  in.angle_bin_count = bins;
  return in;
}

RewardInput at_angle(double combined_angle_rad) {
  RewardInput in;
  in.next.combined_angle = combined_angle_rad;
  return in;
}

}  // namespace

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::Reward<CentredBinReward>);
static_assert(qrecover::Reward<CombinedAngleReward>);
static_assert(!qrecover::Reward<int>);
#endif

TEST_CASE("CentredBinReward is -|4.5 - bin| for 10 bins") {
  const CentredBinReward reward;
  const double expected[10] = {-4.5, -3.5, -2.5, -1.5, -0.5, -0.5, -1.5, -2.5, -3.5, -4.5};
  for (std::size_t bin = 0; bin < 10; ++bin) {
    INFO("bin " << bin);
    CHECK(reward(in_bin(bin, 10)) == expected[bin]);
  }
}

TEST_CASE("CentredBinReward centres on (S - 1) / 2 for other bin counts") {
  const CentredBinReward reward;
  // 5 bins: centre 2
  CHECK(reward(in_bin(2, 5)) == 0.0);
  CHECK(reward(in_bin(0, 5)) == -2.0);
  CHECK(reward(in_bin(4, 5)) == -2.0);
  CHECK(reward(in_bin(3, 5)) == -1.0);
  // 4 bins: centre 1.5
  CHECK(reward(in_bin(1, 4)) == -0.5);
  CHECK(reward(in_bin(2, 4)) == -0.5);
  CHECK(reward(in_bin(0, 4)) == -1.5);
  // 2 bins: centre 0.5
  CHECK(reward(in_bin(0, 2)) == -0.5);
  CHECK(reward(in_bin(1, 2)) == -0.5);
}

TEST_CASE("CentredBinReward looks at the angle bin, not the state index") {
  // With a previous-action state the state index can be large; only the angle bin counts.
  RewardInput in = in_bin(4, 10);
  in.next_state.state = 40;
  CHECK(CentredBinReward{}(in) == -0.5);
}

TEST_CASE("CombinedAngleReward is -|combined angle| / scale") {
  const CombinedAngleReward reward;  // scale 5 deg
  REQUIRE_NOTHROW(reward.validate());
  CHECK(reward(at_angle(0.0)) == 0.0);
  CHECK(reward(at_angle(deg_to_rad(10.0))) == Approx(-2.0));
  CHECK(reward(at_angle(deg_to_rad(-10.0))) == Approx(-2.0));
  CHECK(reward(at_angle(deg_to_rad(-2.5))) == Approx(-0.5));

  const CombinedAngleReward radian{1.0};
  CHECK(radian(at_angle(0.3)) == Approx(-0.3));
  CHECK(radian(at_angle(-1.2)) == Approx(-1.2));
}

TEST_CASE("CombinedAngleReward rejects a non-positive or NaN scale") {
  for (const double scale : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    const std::string msg = qrecover_test::message_of<qrecover::InvalidParameter>(
        [&] { CombinedAngleReward{scale}.validate(); });
    INFO(msg);
    CHECK_THAT(msg, Contains("CombinedAngleReward.scale_rad"));
  }
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>(
                 [] { CombinedAngleReward{-1.0}.validate(); }),
             Contains("scale_rad = -1"));
}

TEST_CASE("a user lambda works as the trainer's reward") {
  // Penalise the distance from the line; also counts its calls.
  int calls = 0;
  const auto distance_penalty = [&calls](const RewardInput& in) {
    ++calls;
    return -std::fabs(in.next.error.cross_track);
  };
  using Penalty = decltype(distance_penalty);
#if QRECOVER_HAS_CONCEPTS
  static_assert(qrecover::Reward<Penalty>);
#endif
  struct Penalised : qrecover::DefaultComponents {
    using Reward = Penalty;
  };
  qrecover::Trainer<Penalised> trainer(
      qrecover::trainer_params(qrecover::presets::optimized(), {}, 3), qrecover::seed_actions(), {},
      {}, distance_penalty);

  qrecover_test::ToyRobot robot;
  const qrecover::StraightLine line({0.0, 0.0}, 0.0);
  const qrecover::EpisodeRecord record =
      trainer.run_episode(robot, line, qrecover::EpisodeMode::train);

  REQUIRE(record.summary.steps > 0);
  REQUIRE(record.steps.size() == record.summary.steps);
  CHECK(calls == static_cast<int>(record.summary.steps));
  double total = 0.0;
  for (const qrecover::StepRecord& s : record.steps) {
    INFO("step " << s.step);
    CHECK(s.reward == -std::fabs(s.cross_track));
    total += s.reward;
  }
  CHECK(record.summary.total_reward == Approx(total));
  CHECK(record.summary.learned_steps > 0);
  CHECK(trainer.table().total_visits() == record.summary.learned_steps);
}
