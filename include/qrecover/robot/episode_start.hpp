// What the trainer tells a robot before an episode.
#pragma once

#include <cstddef>

namespace qrecover {

enum class EpisodeMode { train, evaluate };

inline const char* to_string(EpisodeMode mode) noexcept {
  return mode == EpisodeMode::train ? "train" : "evaluate";
}

/// Told to the robot before an episode starts.
struct EpisodeStart {
  std::size_t index = 0;  ///< episodes started so far in this trainer (train and evaluate)
  EpisodeMode mode = EpisodeMode::train;
};

}  // namespace qrecover
