#include <qrecover/error.hpp>
#include <qrecover/random.hpp>
#include <qrecover/state/edge_binner.hpp>
#include <qrecover/state/uniform_binner.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::UniformBinner;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

double below(double x) { return std::nextafter(x, -kInf); }
double above(double x) { return std::nextafter(x, kInf); }

template <int Bins>
qrecover::EdgeBinner<> edges_of(const UniformBinner<Bins>& uniform) {
  std::vector<double> edges;
  for (std::size_t k = 1; k < uniform.bin_count(); ++k) {
    edges.push_back(uniform.edge(k));
  }
  return qrecover::EdgeBinner<>(edges);
}
}  // namespace

static_assert(UniformBinner<10>::static_bins == 10);
static_assert(UniformBinner<>::static_bins == qrecover::Dynamic);

TEST_CASE("UniformBinner basics") {
  const UniformBinner<4> binner(0.0, 2.0);
  CHECK(binner.bin_count() == 4);
  CHECK(binner.lo() == 0.0);
  CHECK(binner.hi() == 2.0);
  CHECK(binner.edge(1) == 0.5);
  CHECK(binner.edge(3) == 1.5);
  CHECK(binner.bin(-100.0) == 0);
  CHECK(binner.bin(0.0) == 0);
  CHECK(binner.bin(0.49) == 0);
  CHECK(binner.bin(0.5) == 1);
  CHECK(binner.bin(1.0) == 2);
  CHECK(binner.bin(1.999) == 3);
  CHECK(binner.bin(2.0) == 3);
  CHECK(binner.bin(1e300) == 3);
  CHECK(binner.bin(-1e300) == 0);
  CHECK(binner.bin(std::numeric_limits<double>::max()) == 3);
  CHECK(binner.bin(std::numeric_limits<double>::lowest()) == 0);
  const UniformBinner<> one(-1.0, 1.0, 1);
  CHECK(one.bin(-5.0) == 0);
  CHECK(one.bin(5.0) == 0);
}

TEST_CASE("UniformBinner(-25, 25 deg, 10) agrees with the seed binner away from rounding") {
  const UniformBinner<10> uniform(deg_to_rad(-25.0), deg_to_rad(25.0));
  const UniformBinner<> dynamic(deg_to_rad(-25.0), deg_to_rad(25.0), 10);
  const qrecover::SeedBinner seed = qrecover::seed_binner();
  for (std::size_t k = 1; k < 10; ++k) {
    CHECK(uniform.edge(k) == Approx(seed.edges()[k - 1]).margin(1e-14));
  }
  std::size_t compared = 0;
  for (int i = -6000; i <= 6000; ++i) {
    const double degrees = 0.01 * i + 0.003;  // never within 0.003 deg of an edge
    const double v = deg_to_rad(degrees);
    INFO(degrees << " deg");
    REQUIRE(uniform.bin(v) == seed.bin(v));
    REQUIRE(dynamic.bin(v) == seed.bin(v));
    ++compared;
  }
  CHECK(compared == 12001);
  CHECK(uniform.bin(0.0) == 5);
  CHECK(uniform.bin(-0.0) == 5);
}

TEST_CASE("UniformBinner: a value on one of its own edges belongs to the bin above it") {
  const UniformBinner<10> uniform(deg_to_rad(-25.0), deg_to_rad(25.0));
  // Widths that are not exact in binary, so (value - lo) / width rounds across edges.
  const UniformBinner<> tenths(0.1, 0.7, 6);
  const UniformBinner<> thirds(-1.0, 1.0, 3);
  for (const auto* b : {static_cast<const UniformBinner<>*>(&tenths), &thirds}) {
    for (std::size_t k = 1; k < b->bin_count(); ++k) {
      const double edge = b->edge(k);
      INFO("edge " << k << " = " << edge);
      CHECK(b->bin(edge) == k);
      CHECK(b->bin(below(edge)) == k - 1);
      CHECK(b->bin(above(edge)) == k);
    }
  }
  for (std::size_t k = 1; k < 10; ++k) {
    const double edge = uniform.edge(k);
    INFO("edge " << k << " = " << edge);
    CHECK(uniform.bin(edge) == k);
    CHECK(uniform.bin(below(edge)) == k - 1);
  }
}

TEST_CASE("UniformBinner matches the EdgeBinner of its own edges everywhere") {
  qrecover::Rng rng(11);
  const UniformBinner<> odd(-0.3, 1.7, 7);
  const UniformBinner<10> seed_like(deg_to_rad(-25.0), deg_to_rad(25.0));
  const UniformBinner<> many(-3.0, 5.0, 1000);
  std::size_t mismatches = 0;
  auto compare = [&](const auto& uniform) {
    const qrecover::EdgeBinner<> reference = edges_of(uniform);
    const double span = uniform.hi() - uniform.lo();
    for (int i = 0; i < 20000; ++i) {
      const double v = uniform.lo() - 0.1 * span + 1.2 * span * qrecover::uniform01(rng);
      mismatches += static_cast<std::size_t>(uniform.bin(v) != reference.bin(v));
    }
    for (std::size_t k = 1; k < uniform.bin_count(); ++k) {
      for (const double v : {uniform.edge(k), below(uniform.edge(k)), above(uniform.edge(k))}) {
        mismatches += static_cast<std::size_t>(uniform.bin(v) != reference.bin(v));
      }
    }
  };
  compare(odd);
  compare(seed_like);
  compare(many);
  CHECK(mismatches == 0);
}

TEST_CASE("UniformBinner refuses non-finite input") {
  const UniformBinner<> binner(0.0, 1.0, 4);
  for (const double bad : {kNan, kInf, -kInf}) {
    INFO("value = " << bad);
    CHECK_THROWS_AS(binner.bin(bad), InvalidInput);
  }
  CHECK_THROWS_WITH(binner.bin(kNan), Catch::Contains("binner value = nan"));
}

TEST_CASE("UniformBinner rejects bad parameters, naming them") {
  CHECK_THROWS_AS(UniformBinner<>(kNan, 1.0, 4), InvalidParameter);
  CHECK_THROWS_WITH(UniformBinner<>(kNan, 1.0, 4), Catch::Contains("UniformBinner.lo = nan"));
  CHECK_THROWS_WITH(UniformBinner<>(-kInf, 1.0, 4), Catch::Contains("UniformBinner.lo = -inf"));
  CHECK_THROWS_WITH(UniformBinner<>(0.0, kInf, 4), Catch::Contains("UniformBinner.hi = inf"));
  CHECK_THROWS_WITH(UniformBinner<>(1.0, 1.0, 4),
                    Catch::Contains("UniformBinner.hi = 1") && Catch::Contains("lo = 1"));
  CHECK_THROWS_WITH(UniformBinner<>(1.0, 0.5, 4), Catch::Contains("UniformBinner.hi = 0.5"));
  CHECK_THROWS_WITH(UniformBinner<>(0.0, 1.0, 0), Catch::Contains("UniformBinner.bins = 0"));
  CHECK_THROWS_WITH(UniformBinner<>(0.0, 1.0), Catch::Contains("UniformBinner.bins = 0"));
  CHECK_THROWS_WITH(UniformBinner<10>(0.0, 1.0, 5),
                    Catch::Contains("UniformBinner.bins = 5") && Catch::Contains("compile-time"));
  // hi - lo overflows to infinity.
  CHECK_THROWS_WITH(UniformBinner<>(-1e308, 1e308, 10), Catch::Contains("UniformBinner width"));
  // A subnormal range over many bins underflows to zero width.
  CHECK_THROWS_WITH(UniformBinner<>(0.0, 1e-320, 1000000), Catch::Contains("UniformBinner width"));
}
