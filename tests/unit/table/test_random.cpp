#include <qrecover/random.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/statistics.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

using qrecover::Rng;
using qrecover::uniform01;
using qrecover::uniform_index;
using qrecover_test::chi_square_critical_999;
using qrecover_test::chi_square_uniform;

namespace {
// Generators with constant output, to probe the ends of the ranges.
struct AllOnes {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return max(); }
};
struct AllZeros {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return 0; }
};

constexpr std::uint64_t first_output(std::uint64_t seed) {
  Rng rng(seed);
  return rng();
}
}  // namespace

// The generator runs in constant expressions.
static_assert(first_output(42) == 0x15780b2e0c2ec716ULL);
static_assert(Rng::min() == 0);
static_assert(Rng::max() == ~std::uint64_t{0});

TEST_CASE("splitmix64 matches its published reference outputs for state 0") {
  std::uint64_t state = 0;
  CHECK(qrecover::splitmix64(state) == 0xe220a8397b1dcdafULL);
  CHECK(qrecover::splitmix64(state) == 0x6e789e6aa1b965f4ULL);
  CHECK(qrecover::splitmix64(state) == 0x06c45d188009454fULL);
}

TEST_CASE("Rng is xoshiro256** seeded by splitmix64, bit for bit") {
  // Reference values from an independent implementation of both algorithms.
  Rng zero(0);
  CHECK(zero() == 0x99ec5f36cb75f2b4ULL);
  CHECK(zero() == 0xbf6e1f784956452aULL);
  CHECK(zero() == 0x1a5f849d4933e6e0ULL);
  Rng one(1);
  CHECK(one() == 0xb3f2af6d0fc710c5ULL);
  CHECK(one() == 0x853b559647364ceaULL);
  CHECK(one() == 0x92f89756082a4514ULL);
  Rng answer(42);
  CHECK(answer() == 0x15780b2e0c2ec716ULL);
  CHECK(answer() == 0x6104d9866d113a7eULL);
  CHECK(answer() == 0xae17533239e499a1ULL);
}

TEST_CASE("Rng is deterministic for a seed") {
  Rng a(123);
  Rng b(123);
  Rng c(124);
  CHECK(a == b);
  CHECK(a != c);
  int differing = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a();
    REQUIRE(x == b());
    differing += static_cast<int>(x != c());
  }
  CHECK(differing > 990);
  CHECK(Rng() == Rng(0));

  // reseed restarts the sequence; a copy continues it identically.
  a.reseed(123);
  CHECK(a == Rng(123));
  a();
  Rng copy = a;
  CHECK(copy() == a());
}

TEST_CASE("Rng is a UniformRandomBitGenerator for the standard library") {
  std::vector<int> v(20);
  std::iota(v.begin(), v.end(), 0);
  std::vector<int> w = v;
  Rng a(9);
  Rng b(9);
  std::shuffle(v.begin(), v.end(), a);
  std::shuffle(w.begin(), w.end(), b);
  CHECK(v == w);
}

TEST_CASE("uniform_index stays in [0, n)") {
  Rng rng(5);
  for (const std::uint32_t n :
       {1U, 2U, 3U, 7U, 9U, 10U, 1000U, (1U << 31) + 1U, 3U << 30, 0xFFFFFFFFU}) {
    std::uint32_t largest = 0;
    for (int i = 0; i < 20000; ++i) {
      const std::uint32_t k = uniform_index(rng, n);
      REQUIRE(k < n);
      largest = std::max(largest, k);
    }
    INFO("n = " << n << ", largest = " << largest);
    if (n <= 1000) {
      CHECK(largest == n - 1);  // the top value is reachable
    }
  }
  AllOnes ones;
  CHECK(uniform_index(ones, 9) == 8);
  CHECK(uniform_index(ones, 1) == 0);
  AllZeros zeros;
  CHECK(uniform_index(zeros, 8) == 0);  // a power of two never rejects
}

TEST_CASE("uniform_index is roughly uniform") {
  SECTION("n = 9, 90000 draws") {
    Rng rng(2718);
    std::vector<std::uint64_t> counts(9, 0);
    for (int i = 0; i < 90000; ++i) {
      ++counts[uniform_index(rng, 9)];
    }
    const double chi2 = chi_square_uniform(counts);
    INFO("chi-square = " << chi2);
    CHECK(chi2 < chi_square_critical_999(8));
  }
  SECTION("n = 3 * 2^30: without rejection, residues mod 3 would go 1/2, 1/4, 1/4") {
    Rng rng(31415);
    std::vector<std::uint64_t> residues(3, 0);
    for (int i = 0; i < 60000; ++i) {
      ++residues[uniform_index(rng, 3U << 30) % 3];
    }
    const double chi2 = chi_square_uniform(residues);
    INFO("residues " << residues[0] << " " << residues[1] << " " << residues[2]);
    CHECK(chi2 < chi_square_critical_999(2));
  }
}

TEST_CASE("uniform01 lies in [0, 1) and is roughly uniform") {
  Rng rng(161803);
  const int n = 200000;
  std::vector<std::uint64_t> deciles(10, 0);
  double sum = 0.0;
  double smallest = 1.0;
  double largest = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = uniform01(rng);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    smallest = std::min(smallest, u);
    largest = std::max(largest, u);
    ++deciles[static_cast<std::size_t>(u * 10.0)];
  }
  const double mean = sum / n;
  // Standard error of the mean: sqrt(1/12 / n) ~ 0.00065.
  CHECK(mean == Approx(0.5).margin(0.0033));
  CHECK(smallest < 1e-4);
  CHECK(largest > 1.0 - 1e-4);
  const double chi2 = chi_square_uniform(deciles);
  INFO("chi-square = " << chi2);
  CHECK(chi2 < chi_square_critical_999(9));

  AllOnes ones;
  CHECK(uniform01(ones) < 1.0);
  CHECK(uniform01(ones) == 1.0 - 0x1.0p-53);
  AllZeros zeros;
  CHECK(uniform01(zeros) == 0.0);
}

TEST_CASE("Draws are deterministic for a seed") {
  Rng a(77);
  Rng b(77);
  for (int i = 0; i < 500; ++i) {
    REQUIRE(uniform_index(a, 13) == uniform_index(b, 13));
    REQUIRE(uniform01(a) == uniform01(b));
  }
  // Also with the standard 64-bit Mersenne Twister, whose output is fixed by the standard.
  std::mt19937_64 m1(5);
  std::mt19937_64 m2(5);
  for (int i = 0; i < 100; ++i) {
    REQUIRE(uniform_index(m1, 1000) == uniform_index(m2, 1000));
  }
}
