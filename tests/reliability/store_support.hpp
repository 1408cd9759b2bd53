// Trainers run on the toy robot, for the tests of LearnerStore (tests/unit/io and the swap test).
#pragma once

#include <qrecover/qrecover.hpp>

#include "support/qrecover_test/toy_robot.hpp"

#include <cstddef>

namespace qrecover::testing {

/// Runs `episodes` episodes of `trainer` on the toy robot along a straight line.
template <class TrainerT>
void run_toy_episodes(TrainerT& trainer, std::size_t episodes,
                      EpisodeMode mode = EpisodeMode::train) {
  qrecover_test::ToyRobot robot;
  const StraightLine line({0.0, 0.0}, 0.0);
  for (std::size_t i = 0; i < episodes; ++i) {
    trainer.run_episode(robot, line, mode);
  }
}

}  // namespace qrecover::testing
