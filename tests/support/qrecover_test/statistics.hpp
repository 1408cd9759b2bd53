// Goodness-of-fit helpers for tests of random choices. Tests use fixed seeds, so a bound that a
// fair draw passes is deterministic, while a biased draw fails it by orders of magnitude.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace qrecover_test {

/// Pearson's chi-square statistic of observed counts against a uniform expectation.
inline double chi_square_uniform(const std::vector<std::uint64_t>& counts) {
  std::uint64_t total = 0;
  for (const auto c : counts) {
    total += c;
  }
  const double expected = static_cast<double>(total) / static_cast<double>(counts.size());
  double chi2 = 0.0;
  for (const auto c : counts) {
    const double d = static_cast<double>(c) - expected;
    chi2 += d * d / expected;
  }
  return chi2;
}

/// Upper 0.1 % point of the chi-square distribution with `dof` degrees of freedom.
inline double chi_square_critical_999(std::size_t dof) {
  constexpr double table[] = {0.0, 10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12, 27.88};
  if (dof == 0 || dof >= sizeof(table) / sizeof(table[0])) {
    throw std::out_of_range("no chi-square critical value for " + std::to_string(dof) +
                            " degrees of freedom");
  }
  return table[dof];
}

}  // namespace qrecover_test
