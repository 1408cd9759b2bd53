// What the trainer's tests share: the straight line, the seed's optimized trainer, and checks of
// a recorded episode against the rules it must follow.
#pragma once

#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/toy_robot.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace trainer_test {

using Catch::Matchers::Contains;
using qrecover::AbortReason;
using qrecover::EpisodeEnd;
using qrecover::EpisodeMode;
using qrecover::EpisodeRecord;
using qrecover::Pose2D;
using qrecover::StepRecord;
using qrecover::TrainerParams;
using qrecover_test::ToyRobot;

inline const qrecover::StraightLine line({0.0, 0.0}, 0.0);
inline constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

inline qrecover::presets::OptimizedTrainer optimized(const TrainerParams& p) {
  return qrecover::presets::OptimizedTrainer(
      p, qrecover::seed_actions(), qrecover::LeastVisitedExplorer{}, qrecover::VisitCountRate{});
}

inline TrainerParams optimized_params(std::uint64_t seed) {
  return qrecover::trainer_params(qrecover::presets::optimized(), {}, seed);
}

inline bool is_stop(const qrecover::VelocityCommand& c) { return c == qrecover::stop_command; }

/// The robot was left with the zero command.
inline void require_stopped(const ToyRobot& robot) {
  REQUIRE_FALSE(robot.commands.empty());
  CHECK(is_stop(robot.commands.back().command));
  CHECK(is_stop(robot.current_command()));
}

/// The next state of a recorded step, from the combined angle it reports.
template <class TrainerT>
std::size_t next_state_of(const TrainerT& trainer, const StepRecord& s) {
  qrecover::Observation obs;
  obs.combined_angle = s.combined_angle;
  obs.previous_action = s.action;
  return trainer.encoder().encode(obs).state;
}

/// Re-applies an episode's learned steps to `replica` with a learner of the same parameters.
template <class TrainerT, class Table>
void replay(const TrainerT& trainer, const EpisodeRecord& record, Table& replica,
            bool last_is_terminal) {
  const auto& learner = trainer.learner();
  for (std::size_t i = 0; i < record.steps.size(); ++i) {
    const StepRecord& s = record.steps[i];
    if (!s.learned) {
      continue;
    }
    const bool terminated = last_is_terminal && i + 1 == record.steps.size();
    learner.update(
        replica,
        qrecover::Transition{s.state, s.action, s.reward, next_state_of(trainer, s), terminated},
        record.summary.training_episodes_before);
  }
}

/// Whether the recovery guard should have acted at each recorded decision, by its rule.
inline std::vector<bool> guard_rule(const EpisodeRecord& record, std::size_t bins) {
  std::vector<bool> out;
  std::size_t count = 0;
  std::optional<std::size_t> last;
  for (const StepRecord& s : record.steps) {
    const bool extreme = s.state == 0 || s.state + 1 == bins;
    count = !extreme ? 0 : (last && *last == s.state ? count + 1 : 1);
    last = extreme ? std::optional<std::size_t>(s.state) : std::nullopt;
    out.push_back(count > 3);
  }
  return out;
}

/// A sensor that loses the pose (nullopt or NaN) on the ticks [from, to).
inline ToyRobot::Sensor losing_pose(std::size_t from, std::size_t to, bool as_nan) {
  return [=](std::size_t tick, const Pose2D& truth) -> std::optional<Pose2D> {
    if (tick >= from && tick < to) {
      if (as_nan) {
        return Pose2D{nan_value, truth.y, truth.yaw};
      }
      return std::nullopt;
    }
    return truth;
  };
}

}  // namespace trainer_test
