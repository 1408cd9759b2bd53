// End to end: the seed's trainers learn to drive the biased toy robot along a straight line.
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/training/session.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/toy_robot.hpp"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <vector>

namespace {

const qrecover::StraightLine line({0.0, 0.0}, 0.0);

struct Outcome {
  std::size_t learned = 0;             ///< seeds with a passing evaluation within 30 episodes
  std::vector<std::size_t> episodes;   ///< episodes to learn, per learned seed
  std::size_t passing_records_ok = 0;  ///< passing evaluations that really met the criterion
};

/// The seed's protocol on the toy robot (-10 deg/s bias, 0.2 s, 0.2 m/s) for seeds 1..20:
/// train up to 30 episodes, evaluate greedily after every 2, stop at the first pass.
template <class MakeTrainer>
Outcome learn_over_seeds(MakeTrainer make_trainer) {
  Outcome out;
  qrecover::SessionParams session;
  session.episodes = 30;
  session.eval_every = 2;
  session.stop_after_passes = 1;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    auto trainer = make_trainer(seed);
    qrecover_test::ToyRobot robot;
    bool pass_checked = false;
    const qrecover::SessionResult r = qrecover::run_session(
        trainer, robot, line, session, [&](const qrecover::SessionEvent& event) {
          const qrecover::EpisodeRecord& e = event.record;
          const auto& s = e.summary;
          if (s.mode != qrecover::EpisodeMode::evaluate || !s.passed) {
            return;
          }
          // Check the pass independently from the steps: 4 m reached, |y| < 5 cm after x = 1 m.
          bool ok = s.end == qrecover::EpisodeEnd::terminated && !e.steps.empty() &&
                    e.steps.back().pose.x >= 4.0 && s.learned_steps == 0;
          std::size_t in_window = 0;
          for (const qrecover::StepRecord& step : e.steps) {
            if (step.pose.x >= 1.0) {
              ++in_window;
              ok = ok && step.pose.y > -0.05 && step.pose.y < 0.05;
            }
          }
          pass_checked = ok && in_window > 0;
        });
    REQUIRE_FALSE(r.aborted());
    if (r.episodes_to_learn) {
      ++out.learned;
      out.episodes.push_back(*r.episodes_to_learn);
      out.passing_records_ok += pass_checked ? 1U : 0U;
      CHECK(*r.episodes_to_learn <= 30);
      CHECK(r.final_passed());
    }
  }
  return out;
}

std::string describe(const Outcome& o) {
  std::ostringstream s;
  s << o.learned << " of 20 seeds learned; episodes to learn:";
  for (const std::size_t e : o.episodes) {
    s << ' ' << e;
  }
  return s.str();
}

}  // namespace

TEST_CASE("the seed's optimised trainer learns the biased toy robot within 30 episodes") {
  const Outcome o = learn_over_seeds(
      [](std::uint64_t seed) { return qrecover::presets::optimized_trainer(seed); });
  WARN(describe(o));
  CHECK(o.learned >= 18);  // "most" of 20 seeds; 20 seen when written
  CHECK(o.passing_records_ok == o.learned);
}

TEST_CASE("the seed's basic trainer learns it too") {
  const Outcome o =
      learn_over_seeds([](std::uint64_t seed) { return qrecover::presets::basic_trainer(seed); });
  WARN(describe(o));
  CHECK(o.learned >= 18);
  CHECK(o.passing_records_ok == o.learned);
}
