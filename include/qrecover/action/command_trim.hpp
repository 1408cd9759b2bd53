// A learned trim: one turn rate added to every chosen action, integrated from the cross-track
// error while the robot is near the line. The table's nine turn rates are coarse: when the
// correction a damage needs falls between two of them the robot switches between the two, and
// the switching settles off the line, by the lookahead times the heading swing (4 mm at a
// -13 deg/s bias). An integral on the cross-track shifts every action until that offset is
// gone, as a PI controller's integral would; the table keeps choosing, now around the trim.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/error.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover {

struct TrimParams {
  /// Trim change (rad/s) per second per metre of cross-track; 0: no trim (the seed's).
  double gain = 0.0;
  /// The trim moves only while |combined angle| (rad) is below this: near the line. Far from it
  /// the recovery guard and the table's large turns correct, and the trim would wind up.
  double window_rad = deg_to_rad(20.0);  // every bin but the seed's two extreme ones
  double limit_rad_s = 0.5;              ///< |trim| never exceeds this (about 29 deg/s)

  bool enabled() const noexcept { return gain > 0.0; }

  void validate() const {
    require_parameter(std::isfinite(gain) && gain >= 0.0, "TrimParams.gain", gain, "must be >= 0");
    require_parameter(std::isfinite(window_rad) && window_rad > 0.0, "TrimParams.window_rad",
                      window_rad, "must be > 0");
    require_parameter(std::isfinite(limit_rad_s) && limit_rad_s >= 0.0, "TrimParams.limit_rad_s",
                      limit_rad_s, "must be >= 0");
  }
};

class CommandTrim {
public:
  explicit CommandTrim(TrimParams params = {}) : params_(params) { params_.validate(); }

  /// The command actually sent for a chosen action.
  VelocityCommand apply(const VelocityCommand& action) const noexcept {
    return {action.linear, action.angular + rate_rad_s_};
  }

  /// One control period of `period_s` ended with this cross-track (m, > 0 left of the path)
  /// and combined angle (rad).
  void adapt(double cross_track_m, double combined_angle_rad, double period_s) noexcept {
    if (!params_.enabled() || !(std::fabs(combined_angle_rad) < params_.window_rad)) {
      return;
    }
    // Left of the path: turn clockwise a little more.
    rate_rad_s_ = std::clamp(rate_rad_s_ - params_.gain * cross_track_m * period_s,
                             -params_.limit_rad_s, params_.limit_rad_s);
  }

  double rate_rad_s() const noexcept { return rate_rad_s_; }
  /// Restores a trim learnt before (a resumed table); clamped to the limit.
  void set_rate_rad_s(double rate) {
    require_parameter(std::isfinite(rate), "CommandTrim rate (rad/s)", rate, "must be finite");
    rate_rad_s_ = std::clamp(rate, -params_.limit_rad_s, params_.limit_rad_s);
  }
  const TrimParams& params() const noexcept { return params_; }

private:
  TrimParams params_;
  double rate_rad_s_ = 0.0;
};

}  // namespace qrecover
