// The one arg-best loop of the library: greedy, least-visited and count-bonus choices.
#pragma once

#include "qrecover/random.hpp"

#include <cstddef>
#include <cstdint>

namespace qrecover::detail {

/// The index i in [0, n) whose key(i) is best under `better`; exact ties are drawn uniformly
/// with `rng` (reservoir sampling: a draw happens only when a tie is met). n >= 1.
template <class Index, class Key, class Better, class G>
std::size_t best_index(Index n, Key key, Better better, G& rng) {
  std::size_t best = 0;
  auto best_key = key(Index{0});
  std::uint32_t ties = 1;
  for (Index i = 1; i < n; ++i) {
    const auto k = key(i);
    if (better(k, best_key)) {
      best_key = k;
      best = static_cast<std::size_t>(i);
      ties = 1;
    } else if (k == best_key) {
      ++ties;
      if (uniform_index(rng, ties) == 0) {
        best = static_cast<std::size_t>(i);
      }
    }
  }
  return best;
}

}  // namespace qrecover::detail
