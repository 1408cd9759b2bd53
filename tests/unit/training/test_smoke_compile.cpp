#include <qrecover/qrecover.hpp>

#include <catch2/catch.hpp>

TEST_CASE("umbrella header compiles and the seed trainers construct") {
  auto basic = qrecover::seed::basic_trainer(1);
  auto optimized = qrecover::seed::optimized_trainer(2);
  CHECK(basic.table().states() == 10);
  CHECK(optimized.table().actions() == 9);
}
