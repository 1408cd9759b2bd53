// The one C++17 detection helper: is an expression valid for a type, and what is its type.
//
//   template <class T> using size_of_t = decltype(std::declval<const T&>().size());
//   detail::is_detected_v<size_of_t, T>                            // T has size()
//   detail::is_detected_convertible_v<std::size_t, size_of_t, T>  // ... returning a size
//
// Under C++20 the role requirements are concepts (qrecover/concepts.hpp); this is for the
// C++17 checks and for optional members.
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

namespace qrecover::detail {

/// The type of an expression that is not valid: converts to nothing.
struct nonesuch {
  nonesuch() = delete;
  ~nonesuch() = delete;
  nonesuch(const nonesuch&) = delete;
  void operator=(const nonesuch&) = delete;
};

template <class Void, template <class...> class Op, class... Args>
struct detector {
  static constexpr bool value = false;
  using type = nonesuch;
};
template <template <class...> class Op, class... Args>
struct detector<std::void_t<Op<Args...>>, Op, Args...> {
  static constexpr bool value = true;
  using type = Op<Args...>;
};

/// True when Op<Args...> names a type (the expression in Op is valid).
template <template <class...> class Op, class... Args>
inline constexpr bool is_detected_v = detector<void, Op, Args...>::value;

/// Op<Args...>, or nonesuch when it is not valid.
template <template <class...> class Op, class... Args>
using detected_t = typename detector<void, Op, Args...>::type;

/// True when Op<Args...> is valid and converts to To.
template <class To, template <class...> class Op, class... Args>
inline constexpr bool is_detected_convertible_v =
    std::is_convertible_v<detected_t<Op, Args...>, To>;

/// `t.validate()` on a const T: for components whose validate() is optional (rewards).
template <class T>
using validate_t = decltype(std::declval<const T&>().validate());
template <class T>
inline constexpr bool has_validate_v = is_detected_v<validate_t, T>;

/// `e.reserve(states, actions)` and `e.observe(s, a, s')`: optional explorer hooks (the directed
/// explorer sizes its counts once and learns the transitions).
template <class T>
using reserve_t =
    decltype(std::declval<T&>().reserve(std::declval<std::size_t>(), std::declval<std::size_t>()));
template <class T>
inline constexpr bool has_reserve_v = is_detected_v<reserve_t, T>;
template <class T>
using observe_t = decltype(std::declval<T&>().observe(
    std::declval<std::size_t>(), std::declval<std::size_t>(), std::declval<std::size_t>()));
template <class T>
inline constexpr bool has_observe_v = is_detected_v<observe_t, T>;
/// `e.reopen(keep)`: an explorer with counts of its own scales them when learning re-opens.
template <class T>
using reopen_t = decltype(std::declval<T&>().reopen(std::declval<double>()));
template <class T>
inline constexpr bool has_reopen_v = is_detected_v<reopen_t, T>;

/// `t.adaptation()` and `t.reopen_learning()`: a trainer that re-adapts (training/adaptation.hpp).
template <class T>
using adaptation_t = decltype(std::declval<const T&>().adaptation());
template <class T>
inline constexpr bool has_adaptation_v = is_detected_v<adaptation_t, T>;

}  // namespace qrecover::detail
