// The named learners: one source of truth for what "basic" and "optimized" mean, used by
// qrecover-sim, the ROS node, the tests and the benchmarks. A name means one learner everywhere.
//
//   qrecover::LearnerConfig c = qrecover::presets::by_name("optimized");  // run-time sizes
//   qrecover::with_trainer(c, params, [](auto& trainer) { ... });          // with_trainer.hpp
//   auto trainer = qrecover::presets::optimized_trainer(42);  // fixed 10 x 9: seed_trainers.hpp
//   auto best = qrecover::presets::best_trainer(qrecover::presets::best(/*latency_s=*/0.15), 42);
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover/error.hpp"
#include "qrecover/learning/learning_rate.hpp"

#include <fmt/format.h>

#include <string>
#include <string_view>
#include <vector>

namespace qrecover::presets {

/// The seed report's basic learner: random actions, alpha 0.5 lowered by hand to 0.1
/// (LearnerConfig::decay_rate), no discount.
inline LearnerConfig basic() {
  LearnerConfig c;
  c.name = "basic";
  c.explorer = ExplorerKind::random;
  c.rate = RateKind::episode_decay;
  c.learning.gamma = 0.0;
  return c;
}

/// The seed report's optimised learner: least-visited action, alpha = 1 / (1 + n), discount 0.5.
inline LearnerConfig optimized() {
  LearnerConfig c;
  c.name = "optimized";
  c.explorer = ExplorerKind::least_visited;
  c.rate = RateKind::visit_count;
  c.visit_rate = VisitCountRate{1.0, 0.0};
  c.learning.gamma = 0.5;
  return c;
}

/// Our recommended learner (docs/results.md justifies every choice with an ablation):
/// - a count bonus: Q + 1 / sqrt(1 + updates), on tables that start at 0, above every value the
///   negative reward gives: untried actions look best and are tried first (optimistic initial
///   values), and exploration fades as a pair is learnt;
/// - greedy choices among tried actions only: the optimism explores, it does not drive;
/// - alpha = 1 / (1 + n) with no floor: every sample averaged, noise does not move old values;
/// - the continuous combined-angle reward: no tie between the two middle bins;
/// - with latency (latency_s, measured on the robot), the state predicted through the commands
///   in flight and the reward taken once the command has acted;
/// - finer tracking: two 2.5-degree bins either side of zero instead of one 5-degree bin (12
///   states), and a learned trim (10 deg/s per second per metre of cross-track within 20
///   degrees of the line) that moves the nine coarse turn rates until the switching between two
///   of them settles on the line;
/// - re-adaptation: a jump of the mean |TD error| over 100 learnt steps to 3 times its learnt
///   level re-opens learning (visit counts cut to a tenth, values halved toward the initial 0);
/// - a 5 cm lane (the pass band): the shield keeps the robot within it while it learns, and the
///   learner is told each action it refused as one that leaves the lane.
inline LearnerConfig best() {
  LearnerConfig c;
  c.name = "best";
  c.bin_edges_deg = {-20, -15, -10, -5, -2.5, 0, 2.5, 5, 10, 15, 20};
  c.trim_gain = 10.0;
  c.explorer = ExplorerKind::count_bonus;
  c.count_bonus = CountBonusExplorer{1.0};
  c.rate = RateKind::visit_count;
  c.visit_rate = VisitCountRate{1.0, 0.0};
  c.learning.gamma = 0.5;
  c.reward = RewardKind::combined_angle;
  c.predict_state = true;
  c.delay_reward = true;
  c.exploit_tried_only = true;
  c.adaptation = AdaptationParams{ChangeSignal::td_error, 100, 3.0, 0.1, 0.5};
  c.lane.half_width_m = 0.05;
  return c;
}

/// best() told the robot's latency (s, as a step test measures it: qrecover_latency_probe on a
/// ROS robot). best() alone is the tools' form: qrecover-sim tells it the simulated robot's, the
/// ROS node its ~latency_s (or the Magni's).
inline LearnerConfig best(double latency_s) {
  LearnerConfig c = best();
  c.latency_s = latency_s;
  c.latency_told = true;
  return c;
}

inline std::vector<std::string> names() { return {"basic", "optimized", "best"}; }

/// "basic, optimized": the names for a message.
inline std::string names_joined() {
  std::string joined;
  for (const std::string& n : names()) {
    joined += joined.empty() ? n : ", " + n;
  }
  return joined;
}

/// The configuration called `name`; throws InvalidParameter listing the known names.
inline LearnerConfig by_name(std::string_view name) {
  if (name == "basic") {
    return basic();
  }
  if (name == "optimized") {
    return optimized();
  }
  if (name == "best") {
    return best();
  }
  throw_invalid_parameter("config", name, fmt::format("unknown; known names: {}", names_joined()));
}

}  // namespace qrecover::presets
