#include <qrecover/random.hpp>
#include <qrecover/training/statistics.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace stats = qrecover::stats;
using Catch::Matchers::Contains;

namespace {

/// Bit-identical, NaN equal to NaN.
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST_CASE("a count histogram gives the quantiles and mean of its values, bit for bit") {
  qrecover::Rng rng(12);
  for (const std::size_t max : {0, 1, 7, 30, 1000}) {
    for (const std::size_t n : {1, 2, 3, 10, 999, 1000}) {
      CAPTURE(max, n);
      stats::CountHistogram h(max);
      std::vector<double> values;
      for (std::size_t i = 0; i < n; ++i) {
        // Skewed toward small counts, as episodes to learn are.
        const auto limit = static_cast<std::uint32_t>(max + 1);
        const std::size_t v = qrecover::uniform_index(rng, qrecover::uniform_index(rng, limit) + 1);
        h.add(v);
        values.push_back(static_cast<double>(v));
      }
      REQUIRE(h.size() == n);
      for (const double q : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1.0}) {
        CAPTURE(q);
        CHECK(same(h.quantile(q), stats::quantile(values, q)));
      }
      CHECK(same(h.median(), stats::median(values)));
      CHECK(same(h.mean(), stats::mean(values)));
    }
  }
}

TEST_CASE("a count histogram: empty, counts, merge and values above its maximum") {
  stats::CountHistogram h(5);
  CHECK(h.empty());
  CHECK(std::isnan(h.median()));
  CHECK(std::isnan(h.mean()));
  h.add(5);
  h.add(2);
  h.add(2);
  CHECK(h.count(2) == 2);
  CHECK(h.count(6) == 0);
  CHECK(h.quantile(0.5) == 2.0);
  stats::CountHistogram other(5);
  other.add(0);
  h.merge(other);
  CHECK(h.size() == 4);
  CHECK(h.quantile(0.0) == 0.0);
  CHECK(h.mean() == 9.0 / 4.0);
  CHECK_THROWS_WITH(h.add(6), Contains("CountHistogram value = 6") && Contains("maximum 5"));
  CHECK_THROWS_WITH(h.merge(stats::CountHistogram(4)), Contains("CountHistogram maximum = 4"));
  CHECK(h.size() == 4);
}

TEST_CASE("the mean's interval of a visited sample is the vector's, bit for bit") {
  qrecover::Rng rng(3);
  std::vector<double> values;
  std::vector<std::uint32_t> stored;  // the same values kept in another form
  for (int i = 0; i < 777; ++i) {
    const std::uint32_t v = qrecover::uniform_index(rng, 30);
    values.push_back(static_cast<double>(v));
    stored.push_back(v);
  }
  const auto each = [&stored](const auto& f) {
    for (const std::uint32_t v : stored) {
      f(static_cast<double>(v));
    }
  };
  const stats::Interval a = stats::mean_ci95(values);
  const stats::Interval b = stats::mean_ci95_of(each, stored.size());
  CHECK(a.lo == b.lo);
  CHECK(a.hi == b.hi);
  CHECK(stats::mean_of(each) == stats::mean(values));
  CHECK(std::isnan(stats::mean_ci95_of(each, 0).lo));
}
