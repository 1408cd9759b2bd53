// The kinds a learner is assembled from (explorer, rate schedule, reward, state, change signal)
// and the one name of each, as the command line, the ROS parameters and table files spell it.
#pragma once

#include "qrecover/enum_names.hpp"
#include "qrecover/training/adaptation.hpp"

namespace qrecover {

enum class ExplorerKind { random, least_visited, epsilon_greedy, count_bonus, directed };
enum class RateKind { constant, episode_decay, visit_count };
enum class RewardKind { centred_bin, combined_angle };
enum class StateKind { angle, angle_and_previous_action };

// One list per kind: printing, parsing and the lists of choices all read it.
inline constexpr KindName<ExplorerKind> explorer_kind_names[] = {
    {ExplorerKind::random, "random"},
    {ExplorerKind::least_visited, "least-visited"},
    {ExplorerKind::epsilon_greedy, "epsilon-greedy"},
    {ExplorerKind::count_bonus, "count-bonus"},
    {ExplorerKind::directed, "directed"}};
inline constexpr KindName<RateKind> rate_kind_names[] = {{RateKind::constant, "constant"},
                                                         {RateKind::episode_decay, "episode-decay"},
                                                         {RateKind::visit_count, "visit-count"}};
inline constexpr KindName<RewardKind> reward_kind_names[] = {
    {RewardKind::centred_bin, "centred-bin"}, {RewardKind::combined_angle, "combined-angle"}};

inline constexpr KindName<StateKind> state_kind_names[] = {
    {StateKind::angle, "angle"}, {StateKind::angle_and_previous_action, "angle-previous-action"}};

inline constexpr KindName<ChangeSignal> change_signal_names[] = {
    {ChangeSignal::off, "off"},
    {ChangeSignal::td_error, "td-error"},
    {ChangeSignal::tracking, "tracking"}};

inline constexpr const auto& names_of(ChangeSignal /*tag*/) noexcept { return change_signal_names; }
inline constexpr const auto& names_of(ExplorerKind /*tag*/) noexcept { return explorer_kind_names; }
inline constexpr const auto& names_of(RateKind /*tag*/) noexcept { return rate_kind_names; }
inline constexpr const auto& names_of(RewardKind /*tag*/) noexcept { return reward_kind_names; }
inline constexpr const auto& names_of(StateKind /*tag*/) noexcept { return state_kind_names; }

inline const char* to_string(ExplorerKind k) noexcept { return kind_name(k); }
inline const char* to_string(RateKind k) noexcept { return kind_name(k); }
inline const char* to_string(RewardKind k) noexcept { return kind_name(k); }
inline const char* to_string(StateKind k) noexcept { return kind_name(k); }
inline const char* to_string(ChangeSignal k) noexcept { return kind_name(k); }

}  // namespace qrecover
