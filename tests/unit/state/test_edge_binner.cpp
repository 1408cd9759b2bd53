#include <qrecover/concepts.hpp>
#include <qrecover/error.hpp>
#include <qrecover/random.hpp>
#include <qrecover/state/edge_binner.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::EdgeBinner;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::SeedBinner;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

double below(double x) { return std::nextafter(x, -kInf); }
double above(double x) { return std::nextafter(x, kInf); }
}  // namespace

static_assert(SeedBinner::static_bins == 10);
static_assert(EdgeBinner<>::static_bins == qrecover::Dynamic);
static_assert(std::is_same_v<decltype(EdgeBinner{1.0, 2.0}), EdgeBinner<qrecover::Dynamic>>);

TEST_CASE("The seed binner has 10 bins with edges every 5 degrees from -20 to 20") {
  const SeedBinner binner = qrecover::seed_binner();
  REQUIRE(binner.bin_count() == 10);
  REQUIRE(binner.edges().size() == 9);
  for (std::size_t k = 0; k < 9; ++k) {
    CHECK(binner.edges()[k] == deg_to_rad(-20.0 + 5.0 * static_cast<double>(k)));
  }
}

TEST_CASE("Seed bins: < -20, [-20,-15), ..., [15,20), >= 20 degrees") {
  const SeedBinner binner = qrecover::seed_binner();
  struct Case {
    double degrees;
    std::size_t bin;
  };
  const Case cases[] = {
      {-180.0, 0}, {-45.0, 0}, {-20.001, 0}, {-20.0, 1},  {-17.5, 1},  {-15.001, 1},
      {-15.0, 2},  {-10.0, 3}, {-5.0, 4},    {-4.999, 4}, {-0.001, 4}, {0.0, 5},
      {0.001, 5},  {4.999, 5}, {5.0, 6},     {10.0, 7},   {14.999, 7}, {15.0, 8},
      {19.999, 8}, {20.0, 9},  {20.001, 9},  {45.0, 9},   {180.0, 9},
  };
  for (const Case& c : cases) {
    INFO(c.degrees << " deg");
    CHECK(binner.bin(deg_to_rad(c.degrees)) == c.bin);
  }
}

TEST_CASE("Seed bins: a value on an edge belongs to the bin above it") {
  const SeedBinner binner = qrecover::seed_binner();
  for (std::size_t k = 0; k < binner.edges().size(); ++k) {
    const double edge = binner.edges()[k];
    INFO("edge " << k << " = " << edge);
    CHECK(binner.bin(edge) == k + 1);
    CHECK(binner.bin(below(edge)) == k);
    CHECK(binner.bin(above(edge)) == k + 1);
  }
  CHECK(binner.bin(deg_to_rad(20.0)) == 9);
  CHECK(binner.bin(-deg_to_rad(20.0)) == 1);
  CHECK(binner.bin(below(deg_to_rad(20.0))) == 8);
  CHECK(binner.bin(below(deg_to_rad(-20.0))) == 0);
}

TEST_CASE("Seed bins: -0.0 and +0.0 both fall in bin 5, i.e. [0, 5) degrees") {
  const SeedBinner binner = qrecover::seed_binner();
  CHECK(binner.bin(0.0) == 5);
  CHECK(binner.bin(-0.0) == 5);
  CHECK(binner.bin(std::numeric_limits<double>::denorm_min()) == 5);
  CHECK(binner.bin(-std::numeric_limits<double>::denorm_min()) == 4);
}

TEST_CASE("Seed bins: extreme finite values fall in the outer bins") {
  const SeedBinner binner = qrecover::seed_binner();
  CHECK(binner.bin(std::numeric_limits<double>::max()) == 9);
  CHECK(binner.bin(std::numeric_limits<double>::lowest()) == 0);
  CHECK(binner.bin(1e300) == 9);
  CHECK(binner.bin(-1e300) == 0);
}

TEST_CASE("Non-finite input is an InvalidInput, never a bin") {
  const SeedBinner fixed = qrecover::seed_binner();
  const EdgeBinner<> dynamic{-1.0, 0.0, 1.0};
  for (const double bad : {kNan, -kNan, kInf, -kInf}) {
    INFO("value = " << bad);
    CHECK_THROWS_AS(fixed.bin(bad), InvalidInput);
    CHECK_THROWS_AS(dynamic.bin(bad), InvalidInput);
  }
  CHECK_THROWS_WITH(fixed.bin(kNan), Catch::Contains("binner value") && Catch::Contains("nan"));
  CHECK_THROWS_WITH(fixed.bin(-kInf), Catch::Contains("-inf"));
}

TEST_CASE("Bad edges are an InvalidParameter naming the edge index and value") {
  SECTION("duplicate") {
    CHECK_THROWS_AS((EdgeBinner<>{0.0, 1.0, 2.0, 2.0, 3.0}), InvalidParameter);
    CHECK_THROWS_WITH(
        (EdgeBinner<>{0.0, 1.0, 2.0, 2.0, 3.0}),
        Catch::Contains("EdgeBinner.edges[3] = 2") && Catch::Contains("strictly increasing"));
  }
  SECTION("-0.0 repeats 0.0") {
    CHECK_THROWS_WITH((EdgeBinner<>{-1.0, 0.0, -0.0}), Catch::Contains("edges[2]"));
  }
  SECTION("unsorted") {
    CHECK_THROWS_WITH((EdgeBinner<>{0.0, 1.0, 3.0, 2.5}),
                      Catch::Contains("edges[3] = 2.5") && Catch::Contains("edges[2] = 3"));
  }
  SECTION("non-finite") {
    CHECK_THROWS_WITH((EdgeBinner<>{0.0, kNan, 1.0}), Catch::Contains("edges[1] = nan"));
    CHECK_THROWS_WITH((EdgeBinner<>{-kInf, 0.0}), Catch::Contains("edges[0] = -inf"));
    CHECK_THROWS_WITH((EdgeBinner<>{0.0, kInf}), Catch::Contains("edges[1] = inf"));
  }
  SECTION("empty") {
    CHECK_THROWS_WITH(EdgeBinner<>(std::vector<double>{}),
                      Catch::Contains("EdgeBinner.edges.size() = 0"));
  }
  SECTION("compile-time binners check their edges too") {
    using Three = EdgeBinner<3>;
    CHECK_THROWS_WITH(Three(Three::Edges{1.0, 1.0}), Catch::Contains("edges[1] = 1"));
    CHECK_THROWS_WITH((Three{1.0, kNan}), Catch::Contains("edges[1] = nan"));
    CHECK_THROWS_WITH((Three{1.0, 2.0, 3.0}), Catch::Contains("EdgeBinner.edges.size() = 3") &&
                                                  Catch::Contains("must be 2"));
    CHECK_THROWS_WITH(Three(std::vector<double>{1.0}),
                      Catch::Contains("EdgeBinner.edges.size() = 1"));
    CHECK_NOTHROW(Three(std::vector<double>{1.0, 2.0}));
  }
}

TEST_CASE("A single edge gives two bins") {
  const EdgeBinner<2> binner{0.25};
  CHECK(binner.bin_count() == 2);
  CHECK(binner.bin(0.2) == 0);
  CHECK(binner.bin(0.25) == 1);
}

TEST_CASE("Compile-time and run-time edge binners agree") {
  const SeedBinner fixed = qrecover::seed_binner();
  const EdgeBinner<> dynamic(std::vector<double>(fixed.edges().begin(), fixed.edges().end()));
  const EdgeBinner<> from_degrees = qrecover::edge_binner_from_degrees(
      std::vector<double>{-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0});
  REQUIRE(dynamic.bin_count() == 10);
  REQUIRE(from_degrees.edges() == dynamic.edges());

  std::vector<double> values;
  for (int i = -4000; i <= 4000; ++i) {
    values.push_back(deg_to_rad(0.01 * i));
  }
  for (const double edge : fixed.edges()) {
    values.insert(values.end(), {edge, below(edge), above(edge)});
  }
  qrecover::Rng rng(7);
  for (int i = 0; i < 20000; ++i) {
    values.push_back(2.0 * (qrecover::uniform01(rng) - 0.5));
  }
  std::size_t mismatches = 0;
  for (const double v : values) {
    const std::size_t expected = fixed.bin(v);
    mismatches += static_cast<std::size_t>(dynamic.bin(v) != expected);
    mismatches += static_cast<std::size_t>(from_degrees.bin(v) != expected);
  }
  CHECK(mismatches == 0);
}

TEST_CASE("Bins never decrease as the value grows") {
  const SeedBinner binner = qrecover::seed_binner();
  std::size_t previous = 0;
  for (int i = -5000; i <= 5000; ++i) {
    const std::size_t b = binner.bin(deg_to_rad(0.01 * i));
    REQUIRE(b >= previous);
    REQUIRE(b <= previous + 1);
    previous = b;
  }
  CHECK(previous == 9);
}

#if QRECOVER_HAS_CONCEPTS
static_assert(qrecover::Binner<SeedBinner>);
static_assert(qrecover::Binner<EdgeBinner<>>);
#endif
