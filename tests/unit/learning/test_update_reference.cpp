// QLearner::update, which checks the indices once through QTable::entry, gives exactly the
// Bellman update written out with the checked accessors.
#include <qrecover/error.hpp>
#include <qrecover/learning/learning_rate.hpp>
#include <qrecover/learning/q_learner.hpp>
#include <qrecover/random.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

using Catch::Matchers::Contains;
using qrecover::QLearner;
using qrecover::QLearningParams;
using qrecover::Transition;
using qrecover::VisitCountRate;
using qrecover_test::message_of;

namespace {

using Table = qrecover::QTable<6, 4>;

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// The Bellman update written out with rate.alpha() and the checked accessors.
template <class Rate>
void reference_update(Table& t, const Transition& tr, double gamma, const Rate& rate) {
  const double bootstrap = tr.terminated ? 0.0 : gamma * t.max_value(tr.next_state);
  const double old_value = t.value(tr.state, tr.action);
  const double alpha = rate.alpha(0, t.visits(tr.state, tr.action));
  t.set_value(tr.state, tr.action, old_value + alpha * (tr.reward + bootstrap - old_value));
  t.record_visit(tr.state, tr.action);
}

bool same_bits(const Table& a, const Table& b) {
  for (std::size_t s = 0; s < a.states(); ++s) {
    for (std::size_t x = 0; x < a.actions(); ++x) {
      if (bits_of(a.value(s, x)) != bits_of(b.value(s, x)) || a.visits(s, x) != b.visits(s, x)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

TEST_CASE("QLearner<VisitCountRate> learns bit for bit what the general formula gives") {
  const double gamma = 0.5;
  for (const VisitCountRate rate :
       {VisitCountRate{1.0, 0.0}, VisitCountRate{0.6, 0.0}, VisitCountRate{1.0, 0.05}}) {
    INFO("omega " << rate.omega << ", alpha_min " << rate.alpha_min);
    const QLearner<VisitCountRate> learner(QLearningParams{gamma}, rate);
    Table a;
    Table reference;
    qrecover::Rng script(77);
    for (int i = 0; i < 20000; ++i) {
      const Transition tr{qrecover::uniform_index(script, 6), qrecover::uniform_index(script, 4),
                          -static_cast<double>(qrecover::uniform_index(script, 5)),
                          qrecover::uniform_index(script, 6),
                          qrecover::uniform_index(script, 20) == 0};
      const double bootstrap = tr.terminated ? 0.0 : gamma * reference.max_value(tr.next_state);
      const double expected_td = tr.reward + bootstrap - reference.value(tr.state, tr.action);
      REQUIRE(bits_of(learner.update(a, tr, 0)) == bits_of(expected_td));
      reference_update(reference, tr, gamma, rate);
    }
    CHECK(same_bits(a, reference));
    CHECK(a.total_visits() == 20000);
  }
}

TEST_CASE("an update with an index out of range throws, names it and changes nothing") {
  const QLearner<VisitCountRate> learner(QLearningParams{0.5}, VisitCountRate{});
  Table t;
  t.set_value(1, 1, 3.0);
  const Table before = t;
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] {
               learner.update(t, Transition{6, 0, -1.0, 1, false}, 0);
             }),
             Contains("state index = 6"));
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] {
               learner.update(t, Transition{0, 4, -1.0, 1, false}, 0);
             }),
             Contains("action index = 4"));
  CHECK_THAT(message_of<qrecover::InvalidInput>([&] {
               learner.update(t, Transition{0, 0, -1.0, 12, false}, 0);
             }),
             Contains("state index = 12"));
  CHECK(t.values() == before.values());
  CHECK(t.visit_counts() == before.visit_counts());
}
