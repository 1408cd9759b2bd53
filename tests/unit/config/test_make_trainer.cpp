// make_trainer and the named trainer types: a config builds the trainer type a program names,
// the same learner with_trainer builds at run time, and a config that does not fit the type, or
// handles latency without being told it, is refused naming the field.
#include <qrecover/config/presets.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/training/session.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <type_traits>

using Catch::Matchers::Contains;
using qrecover::InvalidParameter;
using qrecover::LearnerConfig;
using qrecover_test::message_of;

namespace {

template <class TrainerT>
qrecover::SessionResult train(TrainerT& trainer) {
  qrecover_test::ToyRobot robot;
  qrecover::SessionParams session;
  session.episodes = 8;
  session.eval_every = 4;
  return qrecover::run_session(trainer, robot, qrecover::StraightLine::from_pose({}), session);
}

}  // namespace

TEST_CASE("the best trainer is a named type: fixed 12 x 9, returned and kept by value") {
  using qrecover::presets::BestTrainer;
  static_assert(BestTrainer::Table::static_states == 12);
  static_assert(BestTrainer::Table::static_actions == 9);
  static_assert(std::is_same_v<BestTrainer::Explorer, qrecover::CountBonusExplorer>);
  struct Node {  // a program that keeps its trainer as a member
    BestTrainer trainer = qrecover::presets::best_trainer(qrecover::presets::best(0.2), 3);
  };
  Node node;
  CHECK(node.trainer.table().states() == 12);
  CHECK(node.trainer.params().latency_s == 0.2);
  CHECK(node.trainer.params().trim.gain > 0.0);
}

TEST_CASE("a named trainer learns exactly as with_trainer's run-time trainer of the same config") {
  const LearnerConfig config = qrecover::presets::best(0.2);
  auto named = qrecover::presets::best_trainer(config, 11);
  const qrecover::SessionResult named_result = train(named);
  const qrecover::TrainerParams params = qrecover::trainer_params(config, {}, 11);
  qrecover::with_trainer(config, params, [&](auto& dynamic) {
    const qrecover::SessionResult dynamic_result = train(dynamic);
    CHECK(dynamic_result.training_episodes == named_result.training_episodes);
    CHECK(dynamic.table().total_visits() == named.table().total_visits());
    const Eigen::MatrixXd dynamic_values = dynamic.table().values();
    const Eigen::MatrixXd named_values = named.table().values();
    CHECK(dynamic_values == named_values);
    CHECK(dynamic.trim().rate_rad_s() == named.trim().rate_rad_s());
  });
  CHECK(named.table().total_visits() > 0);
}

TEST_CASE("the seed's named trainers are built from their presets") {
  const auto optimized = qrecover::presets::optimized_trainer(5, 0.3);
  CHECK(optimized.actions()[0].linear == 0.3);
  CHECK(optimized.params().learning.gamma == qrecover::presets::optimized().learning.gamma);
  const auto basic = qrecover::presets::basic_trainer(5);
  CHECK(basic.params().learning.gamma == 0.0);
}

TEST_CASE("a config that does not fit the trainer type is refused naming the field") {
  using qrecover::presets::BestTrainer;
  LearnerConfig explorer = qrecover::presets::best(0.2);
  explorer.explorer = qrecover::ExplorerKind::least_visited;
  CHECK_THAT(message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(explorer); }),
             Contains("LearnerConfig.explorer = least-visited") &&
                 Contains("built with explorer count-bonus"));
  LearnerConfig bins = qrecover::presets::best(0.2);
  bins.bin_edges_deg = {-10, 0, 10};
  CHECK_THAT(message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(bins); }),
             Contains("LearnerConfig bins (bin_edges_deg.size() + 1) = 4") &&
                 Contains("compile-time count 12"));
  LearnerConfig actions = qrecover::presets::best(0.2);
  actions.actions_deg_s = {-10, 0, 10};
  CHECK_THAT(
      message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(actions); }),
      Contains("LearnerConfig.actions_deg_s.size() = 3") && Contains("compile-time count 9"));
  LearnerConfig reward = qrecover::presets::best(0.2);
  reward.reward = qrecover::RewardKind::centred_bin;
  CHECK_THAT(message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(reward); }),
             Contains("LearnerConfig.reward = centred-bin"));
  CHECK_THAT(message_of<InvalidParameter>([&] {
               qrecover::make_trainer<qrecover::presets::OptimizedTrainer>(
                   qrecover::presets::basic(), 0);
             }),
             Contains("LearnerConfig.explorer = random"));
}

TEST_CASE("a config that handles latency must be told it, however its trainer is built") {
  const LearnerConfig untold = qrecover::presets::best();
  const auto refused = [](const std::string& message) {
    CHECK_THAT(message, Contains("LearnerConfig.latency_s of config 'best' = 0") &&
                            Contains("qrecover_latency_probe"));
  };
  refused(message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(untold); }));
  refused(message_of<InvalidParameter>(
      [&] { qrecover::make_trainer<qrecover::presets::BestTrainer>(untold, 0); }));
  bool called = false;
  refused(message_of<InvalidParameter>([&] {
    qrecover::with_trainer(untold, qrecover::trainer_params(untold, {}, 0),
                           [&](auto&) { called = true; });
  }));
  CHECK_FALSE(called);
  LearnerConfig delayed_only = untold;  // either half of the latency handling needs it
  delayed_only.predict_state = false;
  refused(message_of<InvalidParameter>([&] { qrecover::presets::best_trainer(delayed_only); }));

  LearnerConfig at_once = qrecover::presets::best();  // a robot that acts at once
  at_once.predict_state = false;
  at_once.delay_reward = false;
  CHECK(qrecover::presets::best_trainer(at_once).params().latency_s == 0.0);
  // Told 0 (the tools, measuring a robot that acts at once): built as told.
  CHECK(qrecover::presets::best_trainer(qrecover::presets::best(0.0)).params().predict_state);
  LearnerConfig set_by_hand = qrecover::presets::best();
  set_by_hand.latency_s = 0.15;
  CHECK(qrecover::presets::best_trainer(set_by_hand).params().latency_s == 0.15);
}
