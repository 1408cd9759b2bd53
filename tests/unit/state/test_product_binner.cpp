#include <qrecover/error.hpp>
#include <qrecover/state/edge_binner.hpp>
#include <qrecover/state/product_binner.hpp>
#include <qrecover/state/uniform_binner.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::Dynamic;
using qrecover::IndexDimension;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::ProductBinner;
using qrecover::SeedBinner;

using SeedByAction = ProductBinner<SeedBinner, IndexDimension<9>>;
static_assert(SeedByAction::static_bins == 90);
static_assert(ProductBinner<SeedBinner, IndexDimension<>>::static_bins == Dynamic);
static_assert(ProductBinner<qrecover::EdgeBinner<>, IndexDimension<3>>::static_bins == Dynamic);
static_assert(IndexDimension<9>::static_bins == 9);

TEST_CASE("IndexDimension passes indices through and checks them") {
  const IndexDimension<9> fixed;
  CHECK(fixed.bin_count() == 9);
  CHECK(fixed.bin(0) == 0);
  CHECK(fixed.bin(8) == 8);
  CHECK_THROWS_AS(fixed.bin(9), InvalidInput);
  CHECK_THROWS_WITH(fixed.bin(9),
                    Catch::Contains("IndexDimension index = 9") && Catch::Contains("< 9"));
  const IndexDimension<> dynamic(4);
  CHECK(dynamic.bin_count() == 4);
  CHECK(dynamic.bin(3) == 3);
  CHECK_THROWS_AS(dynamic.bin(4), InvalidInput);
}

TEST_CASE("IndexDimension rejects bad counts, naming the parameter") {
  CHECK_THROWS_AS(IndexDimension<>(0), InvalidParameter);
  CHECK_THROWS_WITH(IndexDimension<>(), Catch::Contains("IndexDimension.count = 0"));
  CHECK_THROWS_WITH(IndexDimension<9>(8),
                    Catch::Contains("IndexDimension.count = 8") && Catch::Contains("compile-time"));
}

TEST_CASE("Seed angle bins x 9 previous actions: outer * 9 + inner, one-to-one") {
  const SeedByAction product(qrecover::seed_binner(), IndexDimension<9>());
  REQUIRE(product.bin_count() == 90);
  // One angle from the middle of each seed bin.
  const double mid_degrees[10] = {-30.0, -17.5, -12.5, -7.5, -2.5, 2.5, 7.5, 12.5, 17.5, 30.0};
  std::vector<int> hits(90, 0);
  for (std::size_t angle_bin = 0; angle_bin < 10; ++angle_bin) {
    for (std::size_t action = 0; action < 9; ++action) {
      const std::size_t state = product.bin(deg_to_rad(mid_degrees[angle_bin]), action);
      INFO("angle bin " << angle_bin << ", action " << action);
      REQUIRE(state < 90);
      CHECK(state == angle_bin * 9 + action);
      CHECK(product.split(state) == std::make_pair(angle_bin, action));
      ++hits[state];
    }
  }
  for (std::size_t s = 0; s < 90; ++s) {
    INFO("state " << s);
    CHECK(hits[s] == 1);
  }
  CHECK(product.bin(0.0, std::size_t{0}) == 45);
  CHECK(product.bin(-0.0, std::size_t{8}) == 53);
  CHECK(product.bin(deg_to_rad(20.0), std::size_t{8}) == 89);
  CHECK(product.bin(deg_to_rad(-20.0), std::size_t{0}) == 9);
  CHECK(product.outer().bin_count() == 10);
  CHECK(product.inner().bin_count() == 9);
}

TEST_CASE("ProductBinner of two scalar binners") {
  const ProductBinner<qrecover::UniformBinner<3>, qrecover::EdgeBinner<>> product(
      qrecover::UniformBinner<3>(0.0, 3.0), qrecover::EdgeBinner<>{10.0, 20.0, 30.0});
  REQUIRE(product.bin_count() == 12);
  CHECK(product.bin(0.5, 5.0) == 0);
  CHECK(product.bin(0.5, 35.0) == 3);
  CHECK(product.bin(1.0, 10.0) == 5);
  CHECK(product.bin(2.9, 29.0) == 10);
  CHECK(product.bin(3.0, 30.0) == 11);
  for (std::size_t s = 0; s < 12; ++s) {
    const auto [outer, inner] = product.split(s);
    CHECK(outer * 4 + inner == s);
    CHECK(outer < 3);
    CHECK(inner < 4);
  }
}

TEST_CASE("ProductBinner passes on its dimensions' errors and checks split()") {
  const ProductBinner<SeedBinner, IndexDimension<>> product(qrecover::seed_binner(),
                                                            IndexDimension<>(5));
  CHECK(product.bin_count() == 50);
  CHECK_THROWS_AS(product.bin(std::numeric_limits<double>::quiet_NaN(), std::size_t{0}),
                  InvalidInput);
  CHECK_THROWS_WITH(product.bin(0.0, std::size_t{5}), Catch::Contains("IndexDimension index = 5"));
  CHECK(product.split(49) == std::make_pair(std::size_t{9}, std::size_t{4}));
  CHECK_THROWS_AS(product.split(50), InvalidInput);
  CHECK_THROWS_WITH(product.split(50),
                    Catch::Contains("ProductBinner state = 50") && Catch::Contains("< 50"));
}
