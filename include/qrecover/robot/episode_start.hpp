// What the trainer tells a robot before an episode.
#pragma once

#include "qrecover/enum_names.hpp"

#include <cstddef>

namespace qrecover {

enum class EpisodeMode { train, evaluate };

inline constexpr KindName<EpisodeMode> episode_mode_names[] = {{EpisodeMode::train, "train"},
                                                               {EpisodeMode::evaluate, "evaluate"}};
inline constexpr const auto& names_of(EpisodeMode /*tag*/) noexcept { return episode_mode_names; }
inline const char* to_string(EpisodeMode mode) noexcept { return kind_name(mode); }

/// Told to the robot before an episode starts.
struct EpisodeStart {
  std::size_t index = 0;  ///< episodes started so far in this trainer (train and evaluate)
  EpisodeMode mode = EpisodeMode::train;
};

}  // namespace qrecover
