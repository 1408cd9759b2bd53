// The kinds a learner is assembled from (explorer, rate schedule, reward, state, change signal)
// and the one name of each, as the command line, the ROS parameters and table files spell it.
#pragma once

#include "qrecover/training/adaptation.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace qrecover {

enum class ExplorerKind { random, least_visited, epsilon_greedy, count_bonus, directed };
enum class RateKind { constant, episode_decay, visit_count };
enum class RewardKind { centred_bin, combined_angle };
enum class StateKind { angle, angle_and_previous_action };

/// A kind and the name the command line, the ROS parameters and table files use for it.
template <class Kind>
struct KindName {
  Kind kind;
  const char* name;
};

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

template <class Kind>
const char* kind_name(Kind kind) noexcept {
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    if (entry.kind == kind) {
      return entry.name;
    }
  }
  return "?";
}
inline const char* to_string(ExplorerKind k) noexcept { return kind_name(k); }
inline const char* to_string(RateKind k) noexcept { return kind_name(k); }
inline const char* to_string(RewardKind k) noexcept { return kind_name(k); }
inline const char* to_string(StateKind k) noexcept { return kind_name(k); }
inline const char* to_string(ChangeSignal k) noexcept { return kind_name(k); }

/// The kind called `name`; nullopt when no kind is.
template <class Kind>
std::optional<Kind> parse_kind(std::string_view name) noexcept {
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    if (name == entry.name) {
      return entry.kind;
    }
  }
  return std::nullopt;
}

/// Every name of a kind, in declaration order.
template <class Kind>
std::vector<std::string> kind_names() {
  std::vector<std::string> out;
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    out.emplace_back(entry.name);
  }
  return out;
}

}  // namespace qrecover
