// A small, fast, seedable random generator and portable draws from it.
//
// Explorers and tie-breaks take the generator from the caller, so every random choice flows
// from one user-set seed. The draws below are defined bit-for-bit (unlike the standard
// distributions), so a seed gives the same run with any standard library.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

namespace qrecover {

/// SplitMix64: used to expand one seed into generator state.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

/// xoshiro256**: a UniformRandomBitGenerator with 64-bit output and 256-bit state.
class Rng {
public:
  using result_type = std::uint64_t;

  constexpr explicit Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  constexpr void reseed(std::uint64_t seed) noexcept {
    std::uint64_t expander = seed;
    for (auto& word : state_) {
      word = splitmix64(expander);
    }
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  constexpr result_type operator()() noexcept {
    const std::uint64_t result = rotl(state_[1] * 5U, 7) * 9U;
    const std::uint64_t t = state_[1] << 17U;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  friend constexpr bool operator==(const Rng& a, const Rng& b) noexcept {
    return a.state_[0] == b.state_[0] && a.state_[1] == b.state_[1] && a.state_[2] == b.state_[2] &&
           a.state_[3] == b.state_[3];
  }
  friend constexpr bool operator!=(const Rng& a, const Rng& b) noexcept { return !(a == b); }

private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << static_cast<unsigned>(k)) | (x >> static_cast<unsigned>(64 - k));
  }
  std::uint64_t state_[4]{};
};

namespace detail {
template <class G>
constexpr bool is_64bit_generator_v =
    std::is_same_v<typename G::result_type, std::uint64_t>&& G::min() == 0 &&
    G::max() == std::numeric_limits<std::uint64_t>::max();
}  // namespace detail

/// Uniform integer in [0, n) for 1 <= n < 2^32 (Lemire's multiply-shift, unbiased).
/// 32-bit arithmetic only, so it is as fast on a 32-bit Raspberry Pi as on x86-64.
template <class G>
constexpr std::uint32_t uniform_index(G& gen, std::uint32_t n) noexcept {
  static_assert(detail::is_64bit_generator_v<G>,
                "qrecover: the random generator must produce full-range 64-bit values "
                "(qrecover::Rng, std::mt19937_64, ...)");
  std::uint64_t product = static_cast<std::uint64_t>(static_cast<std::uint32_t>(gen() >> 32U)) * n;
  auto low = static_cast<std::uint32_t>(product);
  if (low < n) {
    const std::uint32_t threshold = static_cast<std::uint32_t>(-n) % n;
    while (low < threshold) {
      product = static_cast<std::uint64_t>(static_cast<std::uint32_t>(gen() >> 32U)) * n;
      low = static_cast<std::uint32_t>(product);
    }
  }
  return static_cast<std::uint32_t>(product >> 32U);
}

/// Uniform double in [0, 1) with 53 random bits.
template <class G>
constexpr double uniform01(G& gen) noexcept {
  static_assert(detail::is_64bit_generator_v<G>,
                "qrecover: the random generator must produce full-range 64-bit values");
  return static_cast<double>(gen() >> 11U) * 0x1.0p-53;
}

}  // namespace qrecover
