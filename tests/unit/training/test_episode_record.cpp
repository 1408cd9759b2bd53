#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/training/episode_record.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/scripted_robot.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

using Catch::Matchers::Contains;
using qrecover::AbortReason;
using qrecover::EpisodeEnd;
using qrecover::EpisodeMode;
using qrecover::EpisodeRecord;
using qrecover::EpisodeSummary;
using qrecover::PassCriterion;

namespace {
const qrecover::StraightLine line({0.0, 0.0}, 0.0);
}

TEST_CASE("episode ends and abort reasons have names") {
  CHECK(std::string(to_string(EpisodeEnd::terminated)) == "terminated");
  CHECK(std::string(to_string(EpisodeEnd::truncated)) == "truncated");
  CHECK(std::string(to_string(EpisodeEnd::aborted)) == "aborted");
  CHECK(std::string(to_string(AbortReason::none)) == "none");
  CHECK(std::string(to_string(AbortReason::refused)) == "refused");
  CHECK(std::string(to_string(AbortReason::shutdown)) == "shutdown");
  CHECK(std::string(to_string(AbortReason::stale_pose)) == "stale_pose");
}

TEST_CASE("PassCriterion rejects non-positive or NaN values, naming them") {
  const auto message = [](PassCriterion c) {
    return qrecover_test::message_of<qrecover::InvalidParameter>([&] { c.validate(); });
  };
  CHECK_NOTHROW(PassCriterion{}.validate());
  CHECK_THAT(message({0.0, 0.05}), Contains("PassCriterion.window_m = 0"));
  CHECK_THAT(message({-1.0, 0.05}), Contains("PassCriterion.window_m = -1"));
  CHECK_THAT(message({3.0, 0.0}), Contains("PassCriterion.tolerance_m = 0"));
  CHECK_THAT(message({3.0, std::numeric_limits<double>::quiet_NaN()}),
             Contains("PassCriterion.tolerance_m = nan"));
}

TEST_CASE("cross-track statistics over all steps and over the window") {
  qrecover::CrossTrackStats stats;
  const PassCriterion window_from_1m{3.0, 0.05};
  stats.reset(window_from_1m, 4.0);
  EpisodeSummary s;
  stats.write(s);
  CHECK(s.rms_cross_track_m == 0.0);
  CHECK(s.window_steps == 0);
  CHECK(s.window_max_abs_cross_track_m == 0.0);

  stats.add(0.3, 0.5);    // before the window
  stats.add(-0.04, 1.0);  // window starts at exactly 1 m
  stats.add(0.03, 2.0);
  stats.write(s);
  CHECK(s.rms_cross_track_m == Approx(std::sqrt((0.09 + 0.0016 + 0.0009) / 3.0)));
  CHECK(s.window_rms_cross_track_m == Approx(std::sqrt((0.0016 + 0.0009) / 2.0)));
  CHECK(s.window_max_abs_cross_track_m == Approx(0.04));
  CHECK(s.max_abs_cross_track_m == Approx(0.3));  // before the window too
  CHECK(s.window_steps == 2);

  stats.reset(window_from_1m, 4.0);  // forgets everything
  stats.write(s);
  CHECK(s.rms_cross_track_m == 0.0);
  CHECK(s.max_abs_cross_track_m == 0.0);
  CHECK(s.window_steps == 0);
}

TEST_CASE(
    "an episode passes when it reached the goal and stayed below the tolerance in the window") {
  qrecover::CrossTrackStats stats;
  const PassCriterion pass{3.0, 0.05};
  const auto judged = [&](EpisodeEnd end, double window_cross_track) {
    stats.reset(pass, 4.0);
    stats.add(0.3, 0.5);  // before the window: not judged
    stats.add(window_cross_track, 2.0);
    EpisodeSummary s;
    s.end = end;
    stats.write(s);
    return s.passed;
  };
  CHECK(judged(EpisodeEnd::terminated, 0.049));
  CHECK(judged(EpisodeEnd::terminated, -0.049));
  CHECK_FALSE(judged(EpisodeEnd::terminated, 0.05));  // below, not at, the tolerance
  CHECK_FALSE(judged(EpisodeEnd::truncated, 0.0));
  CHECK_FALSE(judged(EpisodeEnd::aborted, 0.0));

  stats.reset(pass, 4.0);
  stats.add(0.0, 0.5);  // never reached the window
  EpisodeSummary s;
  s.end = EpisodeEnd::terminated;
  stats.write(s);
  CHECK_FALSE(s.passed);
}

TEST_CASE("a run 10 cm beside the line fails the 5 cm criterion and passes a 20 cm one") {
  qrecover_test::ScriptedRobot robot({false, false});
  auto strict = qrecover::presets::optimized_trainer(1);
  const EpisodeRecord off = strict.run_episode(robot, line, EpisodeMode::evaluate);
  CHECK(off.summary.end == EpisodeEnd::terminated);
  CHECK(off.summary.rms_cross_track_m == Approx(0.10));
  CHECK(off.summary.window_max_abs_cross_track_m == Approx(0.10));
  CHECK_FALSE(off.summary.passed);

  qrecover::TrainerParams p = qrecover::trainer_params(qrecover::presets::optimized(), {}, 1);
  p.pass.tolerance_m = 0.2;
  qrecover::presets::OptimizedTrainer lenient(p, qrecover::seed_actions(), {}, {});
  CHECK(lenient.run_episode(robot, line, EpisodeMode::evaluate).summary.passed);
}

TEST_CASE("the summary agrees with the recorded steps") {
  auto trainer = qrecover::presets::optimized_trainer(2);
  qrecover_test::ToyRobot robot;
  for (int episode = 0; episode < 8; ++episode) {
    const EpisodeRecord r = trainer.run_episode(
        robot, line, episode % 2 == 0 ? EpisodeMode::train : EpisodeMode::evaluate);
    const EpisodeSummary& s = r.summary;
    INFO("episode " << episode << " " << to_string(s.end));
    REQUIRE(s.steps == r.steps.size());
    REQUIRE(s.steps > 0);
    const double window_start = 4.0 - 3.0;
    double sum_sq = 0.0;
    double window_sum_sq = 0.0;
    double window_max = 0.0;
    std::size_t window_steps = 0;
    std::size_t guarded = 0;
    std::size_t learned = 0;
    for (const qrecover::StepRecord& step : r.steps) {
      sum_sq += step.cross_track * step.cross_track;
      if (step.progress >= window_start) {
        window_sum_sq += step.cross_track * step.cross_track;
        window_max = std::max(window_max, std::fabs(step.cross_track));
        ++window_steps;
      }
      guarded += step.guarded ? 1U : 0U;
      learned += step.learned ? 1U : 0U;
    }
    CHECK(s.rms_cross_track_m == Approx(std::sqrt(sum_sq / static_cast<double>(s.steps))));
    CHECK(s.window_steps == window_steps);
    CHECK(s.window_max_abs_cross_track_m == window_max);
    if (window_steps > 0) {
      CHECK(s.window_rms_cross_track_m ==
            Approx(std::sqrt(window_sum_sq / static_cast<double>(window_steps))));
    }
    CHECK(s.guarded_steps == guarded);
    CHECK(s.learned_steps == learned);
    CHECK(s.progress_m == r.steps.back().progress);
    CHECK(s.passed == (s.end == EpisodeEnd::terminated && window_steps > 0 && window_max < 0.05));
  }
}
