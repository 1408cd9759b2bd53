#include <qrecover/learning/q_learner.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

using Catch::Matchers::Contains;
using qrecover::ConstantRate;
using qrecover::EpisodeDecayRate;
using qrecover::QLearner;
using qrecover::QLearningParams;
using qrecover::Transition;
using qrecover::VisitCountRate;
using qrecover_test::message_of;

namespace {

using Table = qrecover::QTable<4, 3>;

QLearningParams discount(double gamma) {
  QLearningParams p;
  p.gamma = gamma;
  return p;
}

/// Q(3, .) = {-1, 2, 0.5}: max 2. Q(0, 1) = 1.
Table prepared_table() {
  Table t;
  t.set_value(3, 0, -1.0);
  t.set_value(3, 1, 2.0);
  t.set_value(3, 2, 0.5);
  t.set_value(0, 1, 1.0);
  return t;
}

}  // namespace

TEST_CASE("Bellman update with gamma 0 ignores the next state") {
  const QLearner<ConstantRate> learner(discount(0.0), ConstantRate{0.5});
  Table t = prepared_table();
  // target = -1; td = -1 - 1 = -2; Q = 1 + 0.5 * -2 = 0
  const double td = learner.update(t, Transition{0, 1, -1.0, 3, false}, 0);
  CHECK(td == -2.0);
  CHECK(t.value(0, 1) == 0.0);
  // again from 0: td = -1, Q = -0.5
  CHECK(learner.update(t, Transition{0, 1, -1.0, 3, false}, 0) == -1.0);
  CHECK(t.value(0, 1) == -0.5);
  // nothing else moved
  CHECK(t.value(3, 1) == 2.0);
  CHECK(t.value(0, 0) == 0.0);
}

TEST_CASE("Bellman update with gamma 0.5 bootstraps from max Q(s', .)") {
  const QLearner<ConstantRate> learner(discount(0.5), ConstantRate{0.5});
  Table t = prepared_table();
  // target = -1 + 0.5 * 2 = 0; td = 0 - 1 = -1; Q = 1 - 0.5 = 0.5
  CHECK(learner.update(t, Transition{0, 1, -1.0, 3, false}, 0) == -1.0);
  CHECK(t.value(0, 1) == 0.5);
}

TEST_CASE("Bellman update with gamma 1") {
  const QLearner<ConstantRate> learner(discount(1.0), ConstantRate{0.25});
  Table t = prepared_table();
  // Q(1, 2) = 0: target = 3 + 1 * 2 = 5; td = 5; Q = 0.25 * 5 = 1.25
  CHECK(learner.update(t, Transition{1, 2, 3.0, 3, false}, 0) == 5.0);
  CHECK(t.value(1, 2) == 1.25);
  // Q(0, 1) = 1: target = -1 + 2 = 1; td = 0: no change
  CHECK(learner.update(t, Transition{0, 1, -1.0, 3, false}, 0) == 0.0);
  CHECK(t.value(0, 1) == 1.0);
}

TEST_CASE("terminated transitions do not bootstrap; truncated (not terminated) ones do") {
  const QLearner<ConstantRate> learner(discount(0.5), ConstantRate{0.5});
  Table terminated = prepared_table();
  Table truncated = prepared_table();
  // terminated: target = -1; td = -2; Q = 0
  CHECK(learner.update(terminated, Transition{0, 1, -1.0, 3, true}, 0) == -2.0);
  CHECK(terminated.value(0, 1) == 0.0);
  // truncated is just "not terminated": target = -1 + 0.5 * 2 = 0; Q = 0.5
  CHECK(learner.update(truncated, Transition{0, 1, -1.0, 3, false}, 0) == -1.0);
  CHECK(truncated.value(0, 1) == 0.5);
}

TEST_CASE("a self-loop bootstraps from the value before the update") {
  const QLearner<ConstantRate> learner(discount(1.0), ConstantRate{1.0});
  Table t;
  t.set_value(2, 0, 1.0);
  // target = 0 + 1 * max(1, 0, 0) = 1; Q(2, 0) stays 1
  CHECK(learner.update(t, Transition{2, 0, 0.0, 2, false}, 0) == 0.0);
  CHECK(t.value(2, 0) == 1.0);
  // Q(2, 1) = 0: target = 0.5 + 1 = 1.5, alpha 1: Q(2, 1) = 1.5
  CHECK(learner.update(t, Transition{2, 1, 0.5, 2, false}, 0) == 1.5);
  CHECK(t.value(2, 1) == 1.5);
}

TEST_CASE("each update counts one visit of (s, a) only") {
  const QLearner<ConstantRate> learner(discount(0.5), ConstantRate{0.5});
  Table t = prepared_table();
  learner.update(t, Transition{0, 1, -1.0, 3, false}, 0);
  learner.update(t, Transition{0, 1, -1.0, 3, true}, 0);
  learner.update(t, Transition{2, 0, 1.0, 0, false}, 0);
  CHECK(t.visits(0, 1) == 2);
  CHECK(t.visits(2, 0) == 1);
  CHECK(t.visits(3, 1) == 0);  // the next state is not visited
  CHECK(t.total_visits() == 3);
}

TEST_CASE("the visit-count rate sees the count before the update") {
  const QLearner<VisitCountRate> learner(discount(0.0), VisitCountRate{1.0, 0.0});
  Table t;
  // alpha = 1, 1/2, 1/3: the running mean of the rewards 4, 2, 0
  learner.update(t, Transition{1, 1, 4.0, 0, false}, 0);
  CHECK(t.value(1, 1) == 4.0);
  CHECK(t.visits(1, 1) == 1);
  learner.update(t, Transition{1, 1, 2.0, 0, false}, 0);
  CHECK(t.value(1, 1) == 3.0);
  CHECK(t.visits(1, 1) == 2);
  learner.update(t, Transition{1, 1, 0.0, 0, false}, 0);
  CHECK(t.value(1, 1) == Approx(2.0));
  CHECK(t.visits(1, 1) == 3);

  // a pair seen 3 times before: alpha = 1/4
  Table u;
  u.set_visits(2, 2, 3);
  learner.update(u, Transition{2, 2, 8.0, 0, false}, 0);
  CHECK(u.value(2, 2) == 2.0);
  CHECK(u.visits(2, 2) == 4);
}

TEST_CASE("the episode-decay rate sees the episode passed to update") {
  const QLearner<EpisodeDecayRate> learner(discount(0.0), EpisodeDecayRate{});
  Table t;
  learner.update(t, Transition{0, 0, 1.0, 0, false}, 0);  // alpha 0.5
  CHECK(t.value(0, 0) == 0.5);
  learner.update(t, Transition{0, 1, 1.0, 0, false}, 2);  // alpha 0.3
  CHECK(t.value(0, 1) == Approx(0.3));
  learner.update(t, Transition{0, 2, 1.0, 0, false}, 50);  // alpha 0.1
  CHECK(t.value(0, 2) == Approx(0.1));
}

TEST_CASE("the learner works on a dynamic-size table") {
  const QLearner<ConstantRate> learner(discount(0.5), ConstantRate{0.5});
  qrecover::QTable<> t(6, 2);
  t.set_value(5, 1, 4.0);
  // target = 1 + 0.5 * 4 = 3; Q = 1.5
  CHECK(learner.update(t, Transition{0, 0, 1.0, 5, false}, 0) == 3.0);
  CHECK(t.value(0, 0) == 1.5);
  CHECK(t.visits(0, 0) == 1);
}

TEST_CASE("gamma outside [0, 1] or NaN is refused, naming the parameter and value") {
  for (const double gamma : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
    const std::string msg = message_of<qrecover::InvalidParameter>(
        [&] { QLearner<ConstantRate> learner(discount(gamma), ConstantRate{0.5}); });
    INFO(msg);
    CHECK_THAT(msg, Contains("QLearningParams.gamma") && Contains("[0, 1]"));
  }
  CHECK_THAT(message_of<qrecover::InvalidParameter>([] { discount(1.5).validate(); }),
             Contains("gamma = 1.5"));
  CHECK_NOTHROW(QLearner<ConstantRate>(discount(0.0), ConstantRate{0.5}));
  CHECK_NOTHROW(QLearner<ConstantRate>(discount(1.0), ConstantRate{0.5}));
}

TEST_CASE("the learner validates its rate") {
  CHECK_THAT(message_of<qrecover::InvalidParameter>(
                 [] { QLearner<ConstantRate> learner(discount(0.5), ConstantRate{0.0}); }),
             Contains("ConstantRate.value = 0"));
  CHECK_THAT(message_of<qrecover::InvalidParameter>(
                 [] { QLearner<VisitCountRate> learner(discount(0.5), VisitCountRate{-2.0}); }),
             Contains("VisitCountRate.omega = -2"));
}

TEST_CASE("a non-finite reward throws and leaves the table unchanged") {
  const QLearner<VisitCountRate> learner(discount(0.5), VisitCountRate{});
  for (const double reward :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    Table t = prepared_table();
    t.set_visits(0, 1, 2);
    const Table before = t;
    const std::string msg = message_of<qrecover::InvalidInput>([&] {
      learner.update(t, Transition{0, 1, reward, 3, false}, 0);
    });
    INFO(msg);
    CHECK_THAT(msg, Contains("reward") && Contains("finite"));
    CHECK(t.values() == before.values());
    CHECK(t.visit_counts() == before.visit_counts());
  }
}

TEST_CASE("an update that would overflow throws and leaves the table unchanged") {
  const QLearner<ConstantRate> learner(discount(1.0), ConstantRate{1.0});
  Table t;
  const double huge = std::numeric_limits<double>::max();
  t.set_value(3, 0, huge);
  const Table before = t;
  // target = max + 1 * max = inf
  CHECK_THROWS_AS(learner.update(t, Transition{0, 0, huge, 3, false}, 0), qrecover::InvalidInput);
  CHECK(t.values() == before.values());
  CHECK(t.visit_counts() == before.visit_counts());
}
