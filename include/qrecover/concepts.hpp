// Every role a component plays, and what it must offer, in one place.
//
// Under C++20 these are concepts, and qrecover's templates are constrained by them through
// QRECOVER_CONCEPT, so a misfit is reported where it is passed, naming the role. Under C++17
// the same templates take any type; a robot is then checked by check_robot_io<R>()
// (robot/robot_io.hpp) and an explorer by check_explorer<E, Table, G>(), which name each
// missing member: both standards accept and refuse the same types.
#pragma once

#include "qrecover/action/velocity_command.hpp"
#include "qrecover/detail/detect.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/learning/reward_input.hpp"
#include "qrecover/random.hpp"
#include "qrecover/robot/episode_start.hpp"
#include "qrecover/robot/pose_fix.hpp"
#include "qrecover/state/observation.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>

#if __has_include(<version>)
#include <version>
#endif

#if defined(__cpp_concepts) && __cpp_concepts >= 201907L && defined(__cpp_lib_concepts)
#define QRECOVER_HAS_CONCEPTS 1
#include <concepts>
#include <random>
#else
#define QRECOVER_HAS_CONCEPTS 0
#endif

// In a template head, `template <QRECOVER_CONCEPT(Binner) B>` constrains B under C++20 and is
// `template <class B>` under C++17. After a template head, QRECOVER_REQUIRES(Explorer<E, T, G>)
// is a requires-clause under C++20 (a constraint on several parameters) and nothing under C++17.
#if QRECOVER_HAS_CONCEPTS
#define QRECOVER_CONCEPT(...) __VA_ARGS__
#define QRECOVER_REQUIRES(...) requires(__VA_ARGS__)
#else
#define QRECOVER_CONCEPT(...) class
#define QRECOVER_REQUIRES(...)
#endif

namespace qrecover {

namespace detail {
template <class E>
using explorer_validate_t = decltype(std::declval<const E&>().validate());
template <class E>
using explorer_begin_episode_t =
    decltype(std::declval<E&>().begin_episode(std::declval<std::size_t>()));
template <class E, class Table, class G>
using explorer_choose_t = decltype(std::declval<const E&>().choose(
    std::declval<const Table&>(), std::declval<std::size_t>(), std::declval<G&>()));
template <class E, class Table, class G>
using explorer_mutable_choose_t = decltype(std::declval<E&>().choose(
    std::declval<const Table&>(), std::declval<std::size_t>(), std::declval<G&>()));
}  // namespace detail

/// The Explorer requirements one by one, each with its message: the C++17 check (C++20 refuses
/// the same types through the concept), called where a trainer is instantiated.
template <class E, class Table, class G>
constexpr bool check_explorer() {
  static_assert(detail::is_detected_v<detail::explorer_validate_t, E>,
                "Explorer: the explorer type needs `void validate() const`");
  static_assert(detail::is_detected_v<detail::explorer_begin_episode_t, E>,
                "Explorer: the explorer type needs `void begin_episode(std::size_t)`");
  static_assert(detail::is_detected_v<detail::explorer_choose_t, E, Table, G> ||
                    !detail::is_detected_v<detail::explorer_mutable_choose_t, E, Table, G>,
                "Explorer: choose(table, state, rng) must be a const member function (keep "
                "per-episode state in begin_episode)");
  static_assert(detail::is_detected_convertible_v<std::size_t, detail::explorer_mutable_choose_t, E,
                                                  Table, G>,
                "Explorer: the explorer type needs `std::size_t choose(const Table&, std::size_t, "
                "G&) const`");
  return true;
}

}  // namespace qrecover

#if QRECOVER_HAS_CONCEPTS
namespace qrecover {

/// Random bits for explorers and tie-breaks: full-range 64-bit output (Rng, std::mt19937_64).
template <class G>
concept RandomGenerator = std::uniform_random_bit_generator<G> && detail::is_64bit_generator_v<G>;

/// A path to drive: where a pose lies relative to it, and how long it is.
template <class P>
concept Path = requires(const P& path, const Pose2D& pose) {
  { path.project(pose) } -> std::same_as<PathError>;
  { path.length() } -> std::convertible_to<double>;
};

/// Maps a scalar to a bin index; static_bins is the bin count, or Dynamic when known at run time.
template <class B>
concept Binner = requires(const B& b, double x) {
  { B::static_bins } -> std::convertible_to<int>;
  { b.bin_count() } -> std::convertible_to<std::size_t>;
  { b.bin(x) } -> std::convertible_to<std::size_t>;
};

/// Maps an observation to a table row and the bin of its combined angle.
template <class E>
concept StateEncoder = requires(const E& e, const Observation& obs) {
  { E::static_states } -> std::convertible_to<int>;
  { e.state_count() } -> std::convertible_to<std::size_t>;
  { e.angle_bin_count() } -> std::convertible_to<std::size_t>;
  { e.encode(obs) } -> std::same_as<EncodedState>;
};

/// alpha in (0, 1] from the completed training episodes and the earlier updates of the pair.
template <class R>
concept LearningRate = requires(const R& r, std::size_t episode, std::uint64_t visits) {
  r.validate();
  { r.alpha(episode, visits) } -> std::convertible_to<double>;
};

/// What a transition was worth; a validate() member is optional.
template <class R>
concept Reward = requires(const R& r, const RewardInput& in) {
  { r(in) } -> std::convertible_to<double>;
};

/// The Q table that explorers choose from and the learner updates (QTable).
template <class T>
concept ValueTable = requires(const T& t, T& m, std::size_t s, std::size_t a, double v, Rng& rng) {
  { t.states() } -> std::convertible_to<std::size_t>;
  { t.actions() } -> std::convertible_to<std::size_t>;
  { t.max_value(s) } -> std::convertible_to<double>;
  { t.value(s, a) } -> std::convertible_to<double>;
  { t.visits(s, a) } -> std::convertible_to<std::uint64_t>;
  { t.greedy_action(s, rng) } -> std::convertible_to<std::size_t>;
  { t.greedy_tried_action(s, rng) } -> std::convertible_to<std::size_t>;
  { t.least_visited_action(s, rng) } -> std::convertible_to<std::size_t>;
  { m.entry(s, a).value() } -> std::convertible_to<double>;
  { m.entry(s, a).visits() } -> std::convertible_to<std::uint64_t>;
  { m.entry(s, a).record_update(v) } -> std::convertible_to<bool>;
};

/// Picks actions: begin_episode() once before each episode (schedules such as epsilon are
/// evaluated there), then choose() on every step, drawing only from the caller's generator.
/// The parameter names are in the compiler's message: a choose() that is not const is reported
/// as `const_explorer.choose(t, n, rng)` being invalid.
template <class E, class Table, class G>
concept Explorer = ValueTable<Table> && RandomGenerator<G> &&
    requires(const E& const_explorer, E& explorer, const Table& t, std::size_t n, G& rng) {
  const_explorer.validate();
  explorer.begin_episode(n);
  { const_explorer.choose(t, n, rng) } -> std::convertible_to<std::size_t>;
};

/// What the trainer needs of a robot (documented in robot/robot_io.hpp).
template <class R>
concept RobotIO = requires(R& robot, const VelocityCommand& cmd, const EpisodeStart& start) {
  { robot.pose() } -> std::convertible_to<std::optional<Pose2D>>;
  robot.command(cmd);
  { robot.wait_for_tick() } -> std::convertible_to<bool>;
  { robot.begin_episode(start) } -> std::convertible_to<bool>;
};

/// Late absolute fixes (robot/pose_fusion.hpp): poll(now) hands out, one per call, each fix that
/// has arrived by `now` (seconds on the robot's clock since the episode began), oldest first;
/// restart() drops what is pending when that clock starts again.
template <class S>
concept PoseFixSource = requires(S& source, double now_s) {
  { source.poll(now_s) } -> std::convertible_to<std::optional<PoseFix>>;
  source.restart();
};

}  // namespace qrecover
#endif
