// A simulated localizer (AMCL, ceiling fiducials, motion capture): the TRUE pose of a SimRobot
// with Gaussian noise on x, y and yaw, taken at a rate and handed out a latency later, for the
// library's pose fusion (qrecover/robot/pose_fusion.hpp). Deterministic from its seed.
#pragma once

#include "qrecover_sim/gaussian.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include <qrecover/error.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/random.hpp>
#include <qrecover/robot/pose_fix.hpp>
#include <qrecover/robot/pose_fusion.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace qrecover::sim {

struct LocalizationParams {
  /// Fixes are taken at this rate (at most one a control period: the truth is known at ticks).
  double rate_hz = 5.0;
  double noise_m = 0.02;                   ///< std-dev on x and on y
  double yaw_noise_rad = deg_to_rad(1.0);  ///< std-dev on yaw
  double latency_s = 0.2;                  ///< a fix arrives this long after it was taken

  void validate() const {
    require_parameter(std::isfinite(rate_hz) && rate_hz > 0.0, "LocalizationParams.rate_hz",
                      rate_hz, "must be finite and > 0");
    require_parameter(std::isfinite(noise_m) && noise_m >= 0.0, "LocalizationParams.noise_m",
                      noise_m, "must be finite and >= 0");
    require_parameter(std::isfinite(yaw_noise_rad) && yaw_noise_rad >= 0.0,
                      "LocalizationParams.yaw_noise_rad", yaw_noise_rad, "must be finite and >= 0");
    require_parameter(std::isfinite(latency_s) && latency_s >= 0.0, "LocalizationParams.latency_s",
                      latency_s, "must be finite and >= 0");
  }
};

/// The fixes of one SimRobot, a PoseFixSource. poll(now) takes a fix when one is due (now on
/// the robot's clock, seconds since its episode began) and hands out the oldest that has arrived.
class SimLocalization {
public:
  /// The most fixes in flight: a latency of more periods than this loses the oldest.
  static constexpr std::size_t max_pending = 256;

  SimLocalization(const SimRobot& robot, const LocalizationParams& params, std::uint64_t seed)
      : robot_(robot), params_(validated(params)), rng_(seed) {}

  std::optional<PoseFix> poll(double now_s) noexcept {
    const double snap = 1e-6 * robot_.params().period_s;
    if (now_s + snap >= next_s_) {
      take(now_s);
      while (next_s_ <= now_s + snap) {
        next_s_ += 1.0 / params_.rate_hz;
      }
    }
    if (size_ == 0 || pending_[head_].stamp_s + params_.latency_s > now_s + snap) {
      return std::nullopt;
    }
    const PoseFix fix = pending_[head_];
    head_ = (head_ + 1) % max_pending;
    --size_;
    return fix;
  }

  /// The robot's clock starts again: what is in flight belongs to the episode before.
  void restart() noexcept {
    head_ = 0;
    size_ = 0;
    next_s_ = 0.0;
  }

  /// Fixes lost because more than max_pending were in flight.
  std::uint64_t dropped() const noexcept { return dropped_; }
  const LocalizationParams& params() const noexcept { return params_; }

private:
  static const LocalizationParams& validated(const LocalizationParams& p) {
    p.validate();
    return p;
  }

  void take(double now_s) noexcept {
    const Pose2D& truth = robot_.true_pose();
    PoseFix fix{now_s, truth};
    if (params_.noise_m > 0.0) {
      fix.pose.x += params_.noise_m * gaussian_(rng_);
      fix.pose.y += params_.noise_m * gaussian_(rng_);
    }
    if (params_.yaw_noise_rad > 0.0) {
      fix.pose.yaw = wrap_angle(fix.pose.yaw + params_.yaw_noise_rad * gaussian_(rng_));
    }
    if (size_ == max_pending) {
      head_ = (head_ + 1) % max_pending;
      --size_;
      ++dropped_;
    }
    pending_[(head_ + size_) % max_pending] = fix;
    ++size_;
  }

  const SimRobot& robot_;
  LocalizationParams params_;
  Rng rng_;
  GaussianSampler gaussian_;
  std::array<PoseFix, max_pending> pending_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  double next_s_ = 0.0;
  std::uint64_t dropped_ = 0;
};

namespace detail {
/// The source a LocalizedSimRobot fuses, built before the fusion that refers to it.
struct LocalizationHolder {
  SimLocalization source_;
};
}  // namespace detail

/// A SimRobot that learns on its odometry corrected by its localizer's fixes (RobotIO).
class LocalizedSimRobot : private detail::LocalizationHolder,
                          public FusedRobot<SimRobot, SimLocalization> {
public:
  LocalizedSimRobot(SimRobot& robot, const LocalizationParams& localization,
                    const FusionParams& fusion, std::uint64_t seed)
      : detail::LocalizationHolder{SimLocalization(robot, localization, seed)},
        FusedRobot(robot, source_, with_period(fusion, robot.params())) {}
  LocalizedSimRobot(const LocalizedSimRobot&) = delete;
  LocalizedSimRobot& operator=(const LocalizedSimRobot&) = delete;

  const SimLocalization& source() const noexcept { return source_; }

private:
  static FusionParams with_period(FusionParams f, const SimParams& p) noexcept {
    f.period_s = p.period_s;
    return f;
  }
};

static_assert(check_robot_io<LocalizedSimRobot>());

}  // namespace qrecover::sim
