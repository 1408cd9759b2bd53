// A trainer that drives straight on whatever it sees: the route tests' driver, so that what
// they check is the route's feed-forward and corners, not what a table learnt.
#pragma once

#include <qrecover/config/seed_trainers.hpp>

#include <cstddef>

namespace qrecover_test {

/// A basic trainer (speed 0.2 m/s) whose table prefers the neutral action in every state,
/// ending its episodes at `episode_length_m`.
inline qrecover::presets::BasicTrainer straight_on_trainer(double episode_length_m,
                                                           double period_s = 0.2) {
  qrecover::EpisodeSettings episode;
  episode.episode_length_m = episode_length_m;
  episode.max_steps = 3000;
  episode.pass.window_m = 1.0;
  episode.control_period_s = period_s;
  auto trainer = qrecover::presets::basic_trainer(1, /*speed_m_s=*/0.2, episode);
  for (std::size_t s = 0; s < trainer.table().states(); ++s) {
    trainer.table().set_value(s, trainer.actions().neutral(), 1.0);
  }
  return trainer;
}

}  // namespace qrecover_test
