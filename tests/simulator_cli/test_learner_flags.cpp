// qrecover-sim's learner flags against the table of fields (qrecover/config/learner_fields.hpp):
// every field with a flag is set by it, and by nothing else, to the value given.
#include "options.hpp"

#include "qrecover/config/learner_fields.hpp"
#include "qrecover/config/presets.hpp"

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

using qrecover::LearnerConfig;
using qrecover::sim::cli::LearnerFlags;

namespace {

template <class F>
using value_of = typename std::decay_t<F>::value_type;

/// `base` with the flags `args` applied, as qrecover-sim applies them.
LearnerConfig applied(const std::vector<std::string>& args, const LearnerConfig& base,
                      const qrecover::sim::Scenario& scenario = {}) {
  CLI::App app;
  LearnerFlags flags;
  flags.add_to(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
  app.parse(reversed);
  flags.check();
  return flags.apply(base, scenario);
}

/// A valid value of the field other than `current`, as the command line spells it.
template <class F, class T>
std::string other_value(const F& f, const T& current) {
  if constexpr (std::is_same_v<T, bool>) {
    return current ? "false" : "true";
  } else if constexpr (std::is_enum_v<T>) {
    for (const std::string& name : qrecover::kind_names<T>()) {
      if (name != qrecover::to_string(current)) {
        return name;
      }
    }
    return "?";
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return "-1,0,1";
  } else {
    // A quarter into the range (a count: rounded), or the lower bound when that is the value.
    const double lo = f.bounds.lo, hi = std::min(f.bounds.hi, 1000.0);
    double v = lo + (hi - lo) / 4;
    if constexpr (std::is_same_v<T, std::size_t>) {
      v = std::round(v);
    }
    if (v == static_cast<double>(current)) {
      v = lo + (hi - lo) / 8;
    }
    return fmt::format("{}", v);
  }
}

}  // namespace

TEST_CASE("every learner field with a flag is set by its flag and nothing else") {
  // basic, told the simulated latency (0) as qrecover-sim does without --known-latency-s.
  const LearnerConfig base = applied({}, qrecover::presets::basic());
  std::size_t flags = 0;
  qrecover::for_each_learner_field([&](const auto& f) {
    if (f.name.flag == nullptr) {
      return;
    }
    ++flags;
    const std::string value = other_value(f, f.of(base));
    INFO(f.name.flag << " " << value);
    const LearnerConfig got = applied({f.name.flag, value}, base);
    CHECK(f.of(got) != f.of(base));
    // Every other field as it was; a schedule's flag also selects its schedule.
    qrecover::for_each_learner_field([&](const auto& g) {
      if (std::string(g.name.key) == f.name.key) {
        return;
      }
      INFO("and " << g.name.key);
      if (std::string(g.name.key) == "rate" && qrecover::schedule_of(f.when)) {
        CHECK(got.rate == *qrecover::schedule_of(f.when));
      } else {
        CHECK(g.of(got) == g.of(base));
      }
    });
  });
  CHECK(flags == 40);
}

TEST_CASE("--no-recovery is the special case; speed and latency are the scenario's") {
  const LearnerConfig base = qrecover::presets::basic();
  CHECK(!applied({"--no-recovery"}, base).guard.enabled);
  CHECK(applied({}, base).guard.enabled);
  qrecover::sim::Scenario scenario;
  scenario.latency_s = 0.15;
  scenario.speed_m_s = 0.3;
  CHECK(applied({}, base, scenario).latency_s == 0.15);
  CHECK(applied({}, base, scenario).speed_m_s == 0.3);
  CHECK(applied({"--known-latency-s", "0.05"}, base, scenario).latency_s == 0.05);
}

TEST_CASE("a field whose default is the robot's is told the simulated robot's unless given") {
  qrecover::sim::Scenario scenario;
  scenario.latency_s = 0.15;
  scenario.magni_limits = true;
  const LearnerConfig base = qrecover::presets::best();  // told nothing: 0 latency, no limits
  const LearnerConfig told = applied({}, base, scenario);
  CHECK(told.latency_s == 0.15);
  // A robot that acts at once is told so too: the tools build best's trainer from it.
  const LearnerConfig at_once = applied({}, base, qrecover::sim::Scenario{});
  CHECK(at_once.latency_s == 0.0);
  CHECK(at_once.latency_told);
  CHECK_NOTHROW(qrecover::require_latency_told(at_once));
  CHECK(told.acceleration().linear_m_s2 == scenario.acceleration().linear_m_s2);
  CHECK(told.acceleration().angular_rad_s2 == Approx(scenario.acceleration().angular_rad_s2));
  std::size_t robot_fields = 0;
  qrecover::for_each_learner_field([&](const auto& f) {
    if (f.default_from != qrecover::Default::robot) {
      return;
    }
    ++robot_fields;
    INFO(f.name.flag);
    CHECK(f.of(told) != f.of(base));
    const LearnerConfig given = applied({f.name.flag, other_value(f, f.of(told))}, base, scenario);
    CHECK(f.of(given) != f.of(told));
  });
  CHECK(robot_fields == 3);
}

TEST_CASE("the cross-field rules and the schedule rule name the flag") {
  const LearnerConfig base = qrecover::presets::basic();
  CHECK_THROWS_WITH(applied({"--alpha-start", "0.05"}, base), Catch::Contains("--alpha-end"));
  CHECK_THROWS_WITH(applied({"--alpha", "0.3", "--omega", "0.5"}, base),
                    Catch::Contains("--alpha") && Catch::Contains("choose one with --rate"));
  CHECK(applied({"--alpha", "0.3", "--omega", "0.5", "--rate", "constant"}, base).rate ==
        qrecover::RateKind::constant);
  CHECK_THROWS_WITH(applied({"--bin-edges-deg", "5,1"}, base),
                    Catch::Contains("--bin-edges-deg") && Catch::Contains("item 2 (1)"));
  CHECK_THROWS_WITH(applied({"--actions-deg-s", "1,1"}, base),
                    Catch::Contains("--actions-deg-s") && Catch::Contains("repeats item 1"));
}
