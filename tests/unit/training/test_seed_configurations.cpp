// The seed report's two configurations (qrecover/config/seed_trainers.hpp), through the umbrella
// header.
#include <qrecover/qrecover.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/toy_robot.hpp"

#include <cstddef>
#include <iterator>
#include <string>
#include <type_traits>
#include <vector>

namespace presets = qrecover::presets;

static_assert(std::is_same_v<presets::BasicTrainer::Explorer, qrecover::UniformRandomExplorer>);
static_assert(std::is_same_v<presets::BasicTrainer::Rate, qrecover::EpisodeDecayRate>);
static_assert(std::is_same_v<presets::OptimizedTrainer::Explorer, qrecover::LeastVisitedExplorer>);
static_assert(std::is_same_v<presets::OptimizedTrainer::Rate, qrecover::VisitCountRate>);
static_assert(std::is_same_v<presets::OptimizedTrainer::Reward, qrecover::CentredBinReward>);
// fixed-size 10 x 9 table: no heap for the seed's configurations
static_assert(presets::OptimizedTrainer::Table::static_states == 10);
static_assert(presets::OptimizedTrainer::Table::static_actions == 9);

TEST_CASE("the basic configuration: random actions, alpha 0.5 down to 0.1, no discount") {
  auto trainer = presets::basic_trainer(7);
  CHECK(trainer.params().learning.gamma == 0.0);
  CHECK(trainer.params().seed == 7);
  CHECK(trainer.learner().rate().start == 0.5);
  CHECK(trainer.learner().rate().end == 0.1);
  CHECK(trainer.table().states() == 10);
  CHECK(trainer.table().actions() == 9);
  CHECK(trainer.params().episode_length_m == 4.0);
  CHECK(trainer.params().guard.enabled);
  CHECK(trainer.params().guard.max_extreme_steps == 3);
}

TEST_CASE("the optimised configuration: least-tried action, alpha 1/(1+n), discount 0.5") {
  auto trainer = presets::optimized_trainer(8);
  CHECK(trainer.params().learning.gamma == 0.5);
  CHECK(trainer.params().seed == 8);
  CHECK(trainer.learner().rate().omega == 1.0);
  CHECK(trainer.learner().rate().alpha_min == 0.0);
}

TEST_CASE("the seed's actions: 9 turn rates at the given speed") {
  const auto trainer = presets::optimized_trainer(0, 0.3);
  const double expected_deg[9] = {-50, -25, -15, -5, 0, 5, 15, 25, 50};
  for (std::size_t i = 0; i < 9; ++i) {
    CHECK(trainer.actions()[i].linear == 0.3);
    CHECK(trainer.actions()[i].angular == Approx(qrecover::deg_to_rad(expected_deg[i])));
  }
}

TEST_CASE("the seed argument seeds the trainer") {
  const qrecover::StraightLine line({0.0, 0.0}, 0.0);
  const auto first_actions = [&](auto trainer) {
    qrecover_test::ToyRobot robot;
    std::vector<std::size_t> actions;
    for (const auto& s : trainer.run_episode(robot, line, qrecover::EpisodeMode::train).steps) {
      actions.push_back(s.action);
    }
    return actions;
  };
  CHECK(first_actions(presets::basic_trainer(3)) == first_actions(presets::basic_trainer(3)));
  CHECK(first_actions(presets::basic_trainer(3)) != first_actions(presets::basic_trainer(4)));
  CHECK(first_actions(presets::optimized_trainer(3)) ==
        first_actions(presets::optimized_trainer(3)));
  CHECK(first_actions(presets::optimized_trainer(3)) !=
        first_actions(presets::optimized_trainer(4)));
}

TEST_CASE("every kind has one name, and the name parses back to it") {
  const auto round_trip = [](auto kind_tag) {
    using Kind = decltype(kind_tag);
    const std::vector<std::string> names = qrecover::kind_names<Kind>();
    CHECK(names.size() == std::size(qrecover::names_of(Kind{})));
    for (const auto& entry : qrecover::names_of(Kind{})) {
      INFO(entry.name);
      CHECK(std::string(qrecover::to_string(entry.kind)) == entry.name);
      CHECK(qrecover::parse_kind<Kind>(entry.name) == entry.kind);
    }
    CHECK_FALSE(qrecover::parse_kind<Kind>("no-such-kind").has_value());
  };
  round_trip(qrecover::ExplorerKind{});
  round_trip(qrecover::RateKind{});
  round_trip(qrecover::RewardKind{});
  CHECK(qrecover::kind_names<qrecover::ExplorerKind>() ==
        std::vector<std::string>{"random", "least-visited", "epsilon-greedy", "count-bonus",
                                 "directed"});
}

TEST_CASE("the fixed-size seed trainers and the named configurations are the same learners") {
  const qrecover::LearnerConfig basic = qrecover::presets::basic();
  const auto b = qrecover::presets::basic_trainer(1);
  CHECK(b.learner().rate().every_episodes == basic.decay_rate.every_episodes);
  CHECK(b.learner().rate().start == basic.decay_rate.start);
  CHECK(b.params().learning.gamma == basic.learning.gamma);
  const qrecover::LearnerConfig optimized = qrecover::presets::optimized();
  const auto o = qrecover::presets::optimized_trainer(1);
  CHECK(o.params().learning.gamma == optimized.learning.gamma);
  CHECK(o.learner().rate().omega == optimized.visit_rate.omega);
  const auto edges = qrecover::seed_binner().edges();
  REQUIRE(static_cast<std::size_t>(edges.size()) == basic.bin_edges_deg.size());
  for (std::size_t i = 0; i < basic.bin_edges_deg.size(); ++i) {
    CHECK(edges[static_cast<Eigen::Index>(i)] ==
          Approx(qrecover::deg_to_rad(basic.bin_edges_deg[i])));
  }
  for (std::size_t a = 0; a < basic.actions_deg_s.size(); ++a) {
    CHECK(b.actions()[a].angular == Approx(qrecover::deg_to_rad(basic.actions_deg_s[a])));
  }
}
