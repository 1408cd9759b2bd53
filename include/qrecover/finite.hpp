// A finiteness test for the per-step path.
#pragma once

#include <cstdint>
#include <cstring>

namespace qrecover::detail {

/// std::isfinite on the bits: only infinities and NaN have an exponent of all ones. On x86-64
/// this runs in the integer units, which a learning step leaves idle, where a floating-point
/// compare measurably slows the step (docs/performance.md).
inline bool finite_bits(double x) noexcept {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits << 1U) < (std::uint64_t{0x7FF} << 53U);
}

}  // namespace qrecover::detail
