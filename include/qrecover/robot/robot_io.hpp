// What a robot must offer the trainer.
//
//   std::optional<Pose2D> pose()            latest pose; nullopt when stale or invalid
//   void command(const VelocityCommand&)    send a velocity command (held until the next one)
//   bool wait_for_tick()                    block until the next control tick; false on shutdown
//   bool begin_episode(const EpisodeStart&) reset or hand over before an episode; false to stop
//
// The trainer sends qrecover::stop_command when an episode ends, however it ends.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/geometry/pose.hpp"

#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>

#if defined(__cpp_concepts) && __cpp_concepts >= 201907L
#include <concepts>
#endif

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

namespace detail {
template <class R, class = void>
struct has_pose : std::false_type {};
template <class R>
struct has_pose<R, std::void_t<decltype(std::declval<R&>().pose())>>
    : std::is_convertible<decltype(std::declval<R&>().pose()), std::optional<Pose2D>> {};

template <class R, class = void>
struct has_command : std::false_type {};
template <class R>
struct has_command<
    R, std::void_t<decltype(std::declval<R&>().command(std::declval<const VelocityCommand&>()))>>
    : std::true_type {};

template <class R, class = void>
struct has_wait_for_tick : std::false_type {};
template <class R>
struct has_wait_for_tick<R, std::void_t<decltype(std::declval<R&>().wait_for_tick())>>
    : std::is_convertible<decltype(std::declval<R&>().wait_for_tick()), bool> {};

template <class R, class = void>
struct has_begin_episode : std::false_type {};
template <class R>
struct has_begin_episode<
    R, std::void_t<decltype(std::declval<R&>().begin_episode(std::declval<const EpisodeStart&>()))>>
    : std::is_convertible<
          decltype(std::declval<R&>().begin_episode(std::declval<const EpisodeStart&>())), bool> {};
}  // namespace detail

/// C++17 form of the RobotIO requirements.
template <class R>
inline constexpr bool is_robot_io_v = detail::has_pose<R>::value&& detail::has_command<R>::value&&
    detail::has_wait_for_tick<R>::value&& detail::has_begin_episode<R>::value;

#if defined(__cpp_concepts) && __cpp_concepts >= 201907L
template <class R>
concept RobotIO = requires(R& robot, const VelocityCommand& cmd, const EpisodeStart& start) {
  { robot.pose() } -> std::convertible_to<std::optional<Pose2D>>;
  robot.command(cmd);
  { robot.wait_for_tick() } -> std::convertible_to<bool>;
  { robot.begin_episode(start) } -> std::convertible_to<bool>;
};
#endif

/// Fails compilation with one readable message per missing member.
template <class R>
constexpr bool check_robot_io() {
  static_assert(detail::has_pose<R>::value,
                "RobotIO: the robot type needs `std::optional<qrecover::Pose2D> pose()`");
  static_assert(detail::has_command<R>::value,
                "RobotIO: the robot type needs `void command(const qrecover::VelocityCommand&)`");
  static_assert(detail::has_wait_for_tick<R>::value,
                "RobotIO: the robot type needs `bool wait_for_tick()`");
  static_assert(
      detail::has_begin_episode<R>::value,
      "RobotIO: the robot type needs `bool begin_episode(const qrecover::EpisodeStart&)`");
  return true;
}

}  // namespace qrecover
