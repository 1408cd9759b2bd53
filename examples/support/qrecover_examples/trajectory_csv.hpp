// The trajectory CSV that `qrecover-sim train --trajectory-csv` and the ROS node's
// ~trajectory_csv write and the plot script reads: one row per step of every episode. The
// examples' own format, so not part of the installed library (qrecover::example_support).
#pragma once

#include <qrecover/training/episode_record.hpp>

#include <fmt/format.h>

#include <cstddef>
#include <iterator>
#include <string>
#include <string_view>

namespace qrecover {

inline constexpr std::string_view trajectory_csv_header =
    "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track,guarded,shielded\n";

/// Appends the rows of `steps`, of episode `index` driven in `mode` (t: seconds since the
/// episode began, at `period_s`).
template <class Steps>
void append_trajectory_rows(std::string& csv, std::size_t index, std::string_view mode,
                            const Steps& steps, double period_s) {
  for (const StepRecord& r : steps) {
    fmt::format_to(std::back_inserter(csv),
                   "{},{},{},{:.6g},{:.9g},{:.9g},{:.9g},{},{},{},{:.9g},{:d},{:d}\n", index, mode,
                   r.step, static_cast<double>(r.step + 1) * period_s, r.pose.x, r.pose.y,
                   r.pose.yaw, r.state, r.action, r.reward, r.cross_track, r.guarded, r.shielded);
  }
}

/// Appends the rows of `record`'s steps.
inline void append_trajectory_csv(std::string& csv, const EpisodeRecord& record, double period_s) {
  append_trajectory_rows(csv, record.summary.index, to_string(record.summary.mode), record.steps,
                         period_s);
}

}  // namespace qrecover
