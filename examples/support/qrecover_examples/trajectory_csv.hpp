// The trajectory CSV that `qrecover-sim train --trajectory-csv` and the ROS node's
// ~trajectory_csv write and the plot script reads: one row per step of every episode. The
// examples' own format, so not part of the installed library (qrecover::example_support).
#pragma once

#include <qrecover/geometry/pose.hpp>
#include <qrecover/training/episode_record.hpp>

#include <fmt/format.h>

#include <cstddef>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace qrecover {

inline constexpr std::string_view trajectory_csv_header =
    "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track,guarded,shielded\n";
/// The simulator's header: the columns above and the true position at each step (the ROS node
/// has no truth to write).
inline constexpr std::string_view trajectory_csv_header_with_truth =
    "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track,guarded,shielded,true_x,true_y\n";

/// Appends the rows of `steps`, of episode `index` driven in `mode` (t: seconds since the
/// episode began, at `period_s`); with `truth`, one true pose per step, its columns too.
template <class Steps>
void append_trajectory_rows(std::string& csv, std::size_t index, std::string_view mode,
                            const Steps& steps, double period_s,
                            const std::vector<Pose2D>* truth = nullptr) {
  if (truth != nullptr && truth->size() != std::size(steps)) {
    throw std::logic_error(fmt::format("append_trajectory_rows: {} true poses for {} steps",
                                       truth->size(), std::size(steps)));
  }
  std::size_t i = 0;
  for (const StepRecord& r : steps) {
    fmt::format_to(std::back_inserter(csv),
                   "{},{},{},{:.6g},{:.9g},{:.9g},{:.9g},{},{},{},{:.9g},{:d},{:d}", index, mode,
                   r.step, static_cast<double>(r.step + 1) * period_s, r.pose.x, r.pose.y,
                   r.pose.yaw, r.state, r.action, r.reward, r.cross_track, r.guarded, r.shielded);
    if (truth != nullptr) {
      fmt::format_to(std::back_inserter(csv), ",{:.9g},{:.9g}", (*truth)[i].x, (*truth)[i].y);
    }
    csv += '\n';
    ++i;
  }
}

/// Appends the rows of `record`'s steps (and their true poses, when given).
inline void append_trajectory_csv(std::string& csv, const EpisodeRecord& record, double period_s,
                                  const std::vector<Pose2D>* truth = nullptr) {
  append_trajectory_rows(csv, record.summary.index, to_string(record.summary.mode), record.steps,
                         period_s, truth);
}

}  // namespace qrecover
