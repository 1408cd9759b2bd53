// What a robot must offer the trainer.
//
//   std::optional<Pose2D> pose()            latest pose; nullopt when stale or invalid
//   void command(const VelocityCommand&)    send a velocity command (held until the next one)
//   bool wait_for_tick()                    block until the next control tick; false on shutdown
//   bool begin_episode(const EpisodeStart&) reset or hand over before an episode; false to stop
//
// Optional:
//   bool in_motion() const                  true when begin_episode handed the robot over still
//                                           moving under the last episode's commands (no reset:
//                                           a closed route driven lap after lap); the trainer
//                                           then keeps its model of the commands in flight.
//                                           Without it, an episode starts at rest.
//
// The trainer sends qrecover::stop_command when an episode ends, however it ends.
// Under C++20 this is the concept qrecover::RobotIO (concepts.hpp); check_robot_io<R>() is the
// C++17 check, with one message per missing member.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/concepts.hpp"
#include "qrecover/detail/detect.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/episode_start.hpp"

#include <optional>
#include <utility>

namespace qrecover {

namespace detail {
template <class R>
using pose_t = decltype(std::declval<R&>().pose());
template <class R>
using command_t = decltype(std::declval<R&>().command(std::declval<const VelocityCommand&>()));
template <class R>
using wait_for_tick_t = decltype(std::declval<R&>().wait_for_tick());
template <class R>
using begin_episode_t =
    decltype(std::declval<R&>().begin_episode(std::declval<const EpisodeStart&>()));

template <class R>
inline constexpr bool robot_has_pose = is_detected_convertible_v<std::optional<Pose2D>, pose_t, R>;
template <class R>
inline constexpr bool robot_has_command = is_detected_v<command_t, R>;
template <class R>
inline constexpr bool robot_has_wait_for_tick = is_detected_convertible_v<bool, wait_for_tick_t, R>;
template <class R>
inline constexpr bool robot_has_begin_episode = is_detected_convertible_v<bool, begin_episode_t, R>;
template <class R>
using in_motion_t = decltype(std::declval<const R&>().in_motion());
template <class R>
inline constexpr bool robot_has_in_motion = is_detected_convertible_v<bool, in_motion_t, R>;
// More optional members (qrecover/robot/route_driver.hpp): the next episode goes on from the
// last one's motion; the pose on the floor, where the robot knows it (a simulator).
template <class R>
using continue_episode_t =
    decltype(std::declval<R&>().continue_episode(std::declval<const EpisodeStart&>()));
template <class R>
using true_pose_t = decltype(std::declval<const R&>().true_pose());
}  // namespace detail

/// Whether `robot`, its episode just begun, still moves as the last episode left it (its
/// optional `in_motion()`; without one, no: the episode starts at rest).
template <class R>
bool begins_in_motion(const R& robot) {
  if constexpr (detail::robot_has_in_motion<R>) {
    return robot.in_motion();
  } else {
    return false;
  }
}

/// The RobotIO requirements as a C++17 value (what check_robot_io<R>() tests member by member).
template <class R>
inline constexpr bool is_robot_io_v = detail::robot_has_pose<R>&& detail::robot_has_command<R>&&
    detail::robot_has_wait_for_tick<R>&& detail::robot_has_begin_episode<R>;

/// Fails compilation for a type that is not a RobotIO: under C++20 through the concept, under
/// C++17 with one readable message per missing member.
template <QRECOVER_CONCEPT(RobotIO) R>
constexpr bool check_robot_io() {
  static_assert(detail::robot_has_pose<R>,
                "RobotIO: the robot type needs `std::optional<qrecover::Pose2D> pose()`");
  static_assert(detail::robot_has_command<R>,
                "RobotIO: the robot type needs `void command(const qrecover::VelocityCommand&)`");
  static_assert(detail::robot_has_wait_for_tick<R>,
                "RobotIO: the robot type needs `bool wait_for_tick()`");
  static_assert(
      detail::robot_has_begin_episode<R>,
      "RobotIO: the robot type needs `bool begin_episode(const qrecover::EpisodeStart&)`");
  return true;
}

}  // namespace qrecover
