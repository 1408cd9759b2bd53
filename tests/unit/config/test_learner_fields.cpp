// The table of learner fields (qrecover/config/learner_fields.hpp) against the library's
// consumers: validate() keeps to every field's bounds, a table file's header holds every active
// field and nothing else, and each consumer's names are unique.
#include <qrecover/config/learner_fields.hpp>
#include <qrecover/config/presets.hpp>
#include <qrecover/io/learner_file.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::LearnerConfig;

namespace {

template <class F>
using value_of = typename std::decay_t<F>::value_type;

/// Every configuration whose records differ in which fields are active.
std::vector<LearnerConfig> branches() {
  std::vector<LearnerConfig> out{qrecover::presets::basic(), qrecover::presets::optimized(),
                                 qrecover::presets::best()};
  for (const qrecover::ExplorerKind k :
       {qrecover::ExplorerKind::epsilon_greedy, qrecover::ExplorerKind::directed}) {
    LearnerConfig c = qrecover::presets::basic();
    c.explorer = k;
    c.rate = qrecover::RateKind::constant;
    c.reward = qrecover::RewardKind::combined_angle;
    c.guard.enabled = false;
    out.push_back(c);
  }
  return out;
}

std::size_t count_records(const qrecover::io::TableMeta& m, const std::string& key) {
  std::size_t n = 0;
  for (const auto& record : m.hyperparameters) {
    n += record.first == key ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST_CASE("every learner field has a key, help and a ROS parameter, each name used once") {
  std::set<std::string> keys, flags, params, records, paths;
  std::size_t fields = 0;
  const auto unique = [](std::set<std::string>& seen, const char* name) {
    if (name != nullptr) {
      INFO(name);
      CHECK(seen.insert(name).second);
    }
  };
  qrecover::for_each_learner_field([&](const auto& f) {
    ++fields;
    REQUIRE(f.name.key != nullptr);
    INFO(f.name.key);
    CHECK(std::string(f.help).size() > 5);
    CHECK(f.name.param != nullptr);  // the ROS node reads every field
    unique(keys, f.name.key);
    unique(flags, f.name.flag);
    unique(params, f.name.param);
    unique(records, f.name.record);
    unique(paths, f.name.json);
    if constexpr (std::is_same_v<value_of<decltype(f)>, double> ||
                  std::is_same_v<value_of<decltype(f)>, std::size_t>) {
      CHECK(f.bounds.lo < f.bounds.hi);
    }
  });
  CHECK(fields == 42);  // a new field: count it here and give it to every consumer
  // Not set flag by flag: the robot's speed (--speed) and --no-recovery.
  CHECK(flags.size() == fields - 2);
}

TEST_CASE("validate() refuses every number field just outside its bounds, naming it") {
  qrecover::for_each_learner_field([&](const auto& f) {
    using T = value_of<decltype(f)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::size_t>) {
      INFO(f.name.key);
      const std::string name = std::string("LearnerConfig.") + f.name.key + " = ";
      LearnerConfig c = qrecover::presets::best();
      REQUIRE_NOTHROW(c.validate());
      if (f.bounds.hi < 1e6) {  // above 1e6 the count's type or the double's step is the limit
        f.of(c) = static_cast<T>(f.bounds.hi_open ? f.bounds.hi : f.bounds.hi + 1);
        CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
                   Contains(name));
      }
      if (!std::is_unsigned_v<T> || f.bounds.lo > 0) {
        f.of(c) = static_cast<T>(f.bounds.lo_open ? f.bounds.lo : f.bounds.lo - 1);
        CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
                   Contains(name));
      }
      if constexpr (std::is_same_v<T, double>) {
        f.of(c) = std::numeric_limits<double>::quiet_NaN();
        CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
                   Contains(name + "nan"));
      }
    }
  });
}

TEST_CASE("validate() refuses a list against its field's rule, naming the item") {
  LearnerConfig c = qrecover::presets::basic();
  c.bin_edges_deg = {-5, 5, 5};
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
             Contains("LearnerConfig.bin_edges_deg[2] = 5") && Contains("strictly increasing"));
  c.bin_edges_deg = {-5, 180};
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
             Contains("LearnerConfig.bin_edges_deg[1] = 180") && Contains("(-180, 180)"));
  c.bin_edges_deg = {};
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
             Contains("LearnerConfig.bin_edges_deg.size() = 0"));
  c = qrecover::presets::basic();
  c.actions_deg_s = {-5, 0, -5};
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); }),
             Contains("LearnerConfig.actions_deg_s[2] = -5") && Contains("repeats item 1"));
}

TEST_CASE("a table file's header holds every active field once and no inactive one") {
  for (const LearnerConfig& c : branches()) {
    const qrecover::io::TableMeta m = qrecover::io::learner_meta(c, 0);
    std::size_t expected = 0;
    qrecover::for_each_learner_field([&](const auto& f) {
      if (f.name.record == nullptr) {
        return;
      }
      INFO(c.name << ": " << f.name.record);
      const bool written = f.active(c) || f.off_when_inactive;
      CHECK(count_records(m, f.name.record) == (written ? 1u : 0u));
      expected += written ? 1 : 0;
    });
    CHECK(m.hyperparameters.size() == expected);
  }
  // The fields without a record are in the header's own lines.
  LearnerConfig c = qrecover::presets::basic();
  c.guard.enabled = false;
  for (const auto& [key, value] : qrecover::io::learner_meta(c, 0).hyperparameters) {
    if (key == "recovery_steps") {
      CHECK(value == "off");
    }
  }
}

TEST_CASE("the cross-field rules name number fields of the table") {
  for (const qrecover::FieldOrder& rule : qrecover::learner_field_orders) {
    const LearnerConfig c = qrecover::presets::basic();
    CHECK(qrecover::learner_field_number(c, rule.lower) <=
          qrecover::learner_field_number(c, rule.upper));
    CHECK(qrecover::learner_field_names(rule.lower).flag != nullptr);
  }
  CHECK_THROWS_AS(qrecover::learner_field_names("no_such_field"), std::logic_error);
  CHECK(qrecover::learner_field_number(qrecover::presets::basic(), "decay_rate.start") == 0.5);
}
