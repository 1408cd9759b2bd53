// QTable::entry: one index check, then reads and a refusable write of a value and its count.
#include <qrecover/error.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

using Catch::Matchers::Contains;
using qrecover_test::message_of;

namespace {

template <class Table>
Table numbered_table() {
  Table t(4, 3);
  for (std::size_t s = 0; s < 4; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      t.set_value(s, a, static_cast<double>(10 * s + a));
      t.set_visits(s, a, 100 * s + a);
    }
  }
  return t;
}

}  // namespace

TEMPLATE_TEST_CASE("an entry reads the value and visit count of its pair", "",
                   (qrecover::QTable<4, 3>), (qrecover::QTable<>)) {
  TestType t = numbered_table<TestType>();
  for (std::size_t s = 0; s < 4; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      const auto e = t.entry(s, a);
      CHECK(e.value() == t.value(s, a));
      CHECK(e.visits() == t.visits(s, a));
    }
  }
}

TEMPLATE_TEST_CASE("record_update stores a finite value and counts one visit, nothing else", "",
                   (qrecover::QTable<4, 3>), (qrecover::QTable<>)) {
  TestType t = numbered_table<TestType>();
  const TestType before = t;
  auto e = t.entry(2, 1);
  CHECK(e.record_update(-0.25));
  CHECK(e.value() == -0.25);
  CHECK(e.visits() == 202);
  CHECK(t.value(2, 1) == -0.25);
  CHECK(t.visits(2, 1) == 202);
  for (std::size_t s = 0; s < 4; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      if (s != 2 || a != 1) {
        CHECK(t.value(s, a) == before.value(s, a));
        CHECK(t.visits(s, a) == before.visits(s, a));
      }
    }
  }
  CHECK(e.record_update(7.0));
  CHECK(t.value(2, 1) == 7.0);
  CHECK(t.visits(2, 1) == 203);
}

TEMPLATE_TEST_CASE("record_update refuses a non-finite value and leaves the entry as it was", "",
                   (qrecover::QTable<4, 3>), (qrecover::QTable<>)) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    INFO(bad);
    TestType t = numbered_table<TestType>();
    const TestType before = t;
    auto e = t.entry(3, 2);
    CHECK_FALSE(e.record_update(bad));
    CHECK(e.value() == 32.0);
    CHECK(e.visits() == 302);
    CHECK(t.values() == before.values());
    CHECK(t.visit_counts() == before.visit_counts());
  }
}

TEMPLATE_TEST_CASE("entry() refuses an index out of range and names it", "",
                   (qrecover::QTable<4, 3>), (qrecover::QTable<>)) {
  TestType t = numbered_table<TestType>();
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] { t.entry(4, 0); }),
             Contains("state index = 4") && Contains("< 4"));
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] { t.entry(0, 3); }),
             Contains("action index = 3") && Contains("< 3"));
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] { t.entry(9, 7); }),
             Contains("state index = 9"));
  CHECK_THAT(message_of<qrecover::InvalidInput>(
                 [&] { t.entry(std::numeric_limits<std::size_t>::max(), 0); }),
             Contains("state index = 18446744073709551615"));
}
