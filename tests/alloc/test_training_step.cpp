// After warm-up, training steps allocate nothing. The counting allocator of tests/support
// replaces every global allocation function; 10,000 training steps through qrecover::Trainer
// must count zero, on a toy robot and on the simulator, as must stepping the damaged simulator
// itself and the experiment path (Scenario, with_trainer). A control section shows that the
// counter does count.
#include "qrecover_sim/scenario.hpp"
#include "support/qrecover_test/counting_allocator.hpp"

#include <qrecover/qrecover.hpp>
#include <qrecover_sim/localization.hpp>
#include <qrecover_sim/sim_robot.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <vector>

using qrecover_test::AllocationCounts;
using qrecover_test::start_counting;
using qrecover_test::stop_counting;

namespace {

/// Keeps the compiler from proving a pointer unused and eliding its allocation.
template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

/// A minimal RobotIO that allocates nothing itself: an exact unicycle whose turn rate is
/// biased (the damage), starting each episode a little off the path.
class BiasedUnicycle {
public:
  explicit BiasedUnicycle(std::uint64_t seed) : rng_(seed) {}

  std::optional<qrecover::Pose2D> pose() const noexcept { return pose_; }
  void command(const qrecover::VelocityCommand& cmd) noexcept { cmd_ = cmd; }
  bool wait_for_tick() noexcept {
    const double w = cmd_.angular + (cmd_.linear != 0.0 ? bias_rad_s_ : 0.0);
    const double dt = 0.2;
    const double yaw = pose_.yaw + w * dt;
    if (std::fabs(w) < 1e-12) {
      pose_.x += cmd_.linear * dt * std::cos(pose_.yaw);
      pose_.y += cmd_.linear * dt * std::sin(pose_.yaw);
    } else {
      pose_.x += cmd_.linear / w * (std::sin(yaw) - std::sin(pose_.yaw));
      pose_.y -= cmd_.linear / w * (std::cos(yaw) - std::cos(pose_.yaw));
    }
    pose_.yaw = qrecover::wrap_angle(yaw);
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) noexcept {
    pose_ = {0.0, 0.1 * (qrecover::uniform01(rng_) - 0.5),
             qrecover::deg_to_rad(10.0) * (qrecover::uniform01(rng_) - 0.5)};
    cmd_ = qrecover::stop_command;
    return true;
  }

private:
  qrecover::Rng rng_;
  qrecover::Pose2D pose_{};
  qrecover::VelocityCommand cmd_{};
  double bias_rad_s_ = qrecover::deg_to_rad(-10.0);
};

struct Counted {
  std::size_t allocations = 0;
  std::size_t deallocations = 0;
  std::size_t steps = 0;
  std::size_t learned_steps = 0;
  std::size_t episodes = 0;
};

/// Runs one warm-up episode, then training episodes until at least `steps` steps have run,
/// counting heap allocations over the second part only.
template <class TrainerT, class Robot, class PathT>
Counted count_training(TrainerT& trainer, Robot& robot, const PathT& path, std::size_t steps) {
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record);  // warm-up
  Counted c;
  start_counting();
  while (c.steps < steps) {
    const qrecover::EpisodeSummary& s =
        trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record);
    c.steps += s.steps;
    c.learned_steps += s.learned_steps;
    ++c.episodes;
    if (s.steps == 0) {
      break;  // the robot stopped: fail below rather than loop forever
    }
  }
  const AllocationCounts counts = stop_counting();
  c.allocations = counts.allocations;
  c.deallocations = counts.deallocations;
  return c;
}

void check_no_allocation(const Counted& c, std::size_t steps) {
  INFO("episodes " << c.episodes << ", steps " << c.steps << ", learned " << c.learned_steps);
  REQUIRE(c.steps >= steps);
  CHECK(c.learned_steps > steps / 2);  // it really learned, not just drove
  CHECK(c.allocations == 0);
  CHECK(c.deallocations == 0);
}

constexpr std::size_t kSteps = 10000;

qrecover::sim::SimParams damaged_sim(std::uint64_t seed) {
  qrecover::sim::SimParams p;
  p.damage.bias_rad_s = -0.17;
  p.damage.motor_ratio = 0.9;
  p.damage.latency_s = 0.4;
  p.damage.turn_noise_rad_s = 0.02;
  p.damage.pose_noise_m = 0.005;
  p.random_start = true;
  p.seed = seed;
  return p;
}

}  // namespace

TEST_CASE("the counter counts every form of allocation in a control section") {
  // Counts are read into locals and checked after counting stops: a CHECK may allocate.
  start_counting();
  {
    int* volatile one = new int(1);
    delete one;
  }
  const AllocationCounts single = qrecover_test::allocation_counts();
  {
    int* volatile many = new int[16];
    delete[] many;
    int* volatile quiet = new (std::nothrow) int(2);
    delete quiet;
    struct alignas(64) Wide {
      double v[8];
    };
    Wide* volatile wide = new Wide{};
    delete wide;
    Wide* volatile wides = new Wide[3];
    delete[] wides;
    Wide* volatile quiet_wide = new (std::nothrow) Wide{};
    delete quiet_wide;
  }
  const AllocationCounts forms = qrecover_test::allocation_counts();
  {
    std::vector<double> v(100, 1.0);
    escape(v.data());
    auto owned = std::make_unique<std::string>(64, 'x');
    escape(owned.get());
  }
  const AllocationCounts library = stop_counting();
  CHECK(single.allocations == 1);
  CHECK(single.deallocations == 1);
  CHECK(forms.allocations == 6);
  CHECK(forms.deallocations == 6);
  CHECK(library.allocations == 9);  // vector buffer, unique_ptr's string, the string's buffer
  CHECK(library.deallocations == 9);
  // Stopped means stopped.
  {
    int* volatile after = new int(3);
    delete after;
  }
  CHECK(qrecover_test::allocation_counts().allocations == 9);
}

TEST_CASE("10,000 training steps on a toy robot allocate nothing after warm-up") {
  const qrecover::StraightLine path({0.0, 0.0}, 0.0);

  SECTION("the seed's optimised trainer, every step recorded") {
    auto trainer = qrecover::presets::optimized_trainer(7);
    BiasedUnicycle robot(7);
    check_no_allocation(count_training(trainer, robot, path, kSteps), kSteps);
  }
  SECTION("the seed's basic trainer, no step records") {
    qrecover::TrainerParams params = qrecover::trainer_params(qrecover::presets::basic(), {}, 8);
    params.record_steps = false;
    qrecover::presets::BasicTrainer trainer(params, qrecover::seed_actions(),
                                            qrecover::UniformRandomExplorer{},
                                            qrecover::EpisodeDecayRate{});
    BiasedUnicycle robot(8);
    check_no_allocation(count_training(trainer, robot, path, kSteps), kSteps);
  }
  SECTION("epsilon-greedy over a latency-augmented state, sizes known only at run time") {
    using Encoder = qrecover::AngleAndPreviousActionState<qrecover::EdgeBinner<qrecover::Dynamic>,
                                                          qrecover::Dynamic>;
    using TrainerT = qrecover::Trainer<qrecover::Components<
        qrecover::ActionSet<qrecover::Dynamic>, qrecover::EpsilonGreedyExplorer,
        qrecover::VisitCountRate, qrecover::CentredBinReward, Encoder>>;
    const auto edges = qrecover::seed_binner().edges();
    const auto actions = qrecover::ActionSet<qrecover::Dynamic>::from_angular_deg(
        qrecover::seed_turn_rates_deg_s, 0.2);
    TrainerT trainer(qrecover::trainer_params(qrecover::presets::optimized(), {}, 9), actions,
                     qrecover::EpsilonGreedyExplorer{}, qrecover::VisitCountRate{},
                     qrecover::CentredBinReward{},
                     Encoder(qrecover::EdgeBinner<qrecover::Dynamic>(
                                 std::vector<double>(edges.begin(), edges.end())),
                             actions.size()));
    BiasedUnicycle robot(9);
    check_no_allocation(count_training(trainer, robot, path, kSteps), kSteps);
  }
}

TEST_CASE("10,000 training steps in the damaged simulator allocate nothing after warm-up") {
  qrecover::sim::SimRobot robot(damaged_sim(11));
  const qrecover::StraightLine path = robot.path();
  auto trainer = qrecover::presets::optimized_trainer(11);
  check_no_allocation(count_training(trainer, robot, path, kSteps), kSteps);
}

TEST_CASE(
    "10,000 training steps on a localized simulator (late, noisy fixes fused) allocate nothing") {
  qrecover::sim::SimParams p = damaged_sim(13);
  p.damage.wheel_radius_scale = 0.97;
  qrecover::sim::SimRobot robot(p);
  qrecover::sim::LocalizationParams fixes;  // 5 Hz, 2 cm, 1 deg, 0.2 s late
  qrecover::sim::LocalizedSimRobot localized(robot, fixes, qrecover::FusionParams{}, 13);
  auto trainer = qrecover::presets::optimized_trainer(13);
  check_no_allocation(count_training(trainer, localized, robot.path(), kSteps), kSteps);
  CHECK(localized.fusion().counts().applied > kSteps / 2);  // the fixes were fused
}

TEST_CASE("stepping a fully damaged, noisy, delayed, ramping simulator allocates nothing") {
  qrecover::sim::SimParams p = damaged_sim(12);
  p.robot.acceleration_limits = true;
  p.damage.wheel_radius_scale = 0.98;
  p.damage.odom_yaw_drift_rad_per_m = 0.01;
  p.damage.latency_s = 0.6;
  p.change = qrecover::sim::DamageChange{2, p.damage};
  p.change->after.latency_s = 1.0;
  qrecover::sim::SimRobot robot(p);

  // No warm-up: episode resets, the damage change and the growing latency queue count too.
  double sum = 0.0;
  start_counting();
  for (std::size_t episode = 0; episode < 6; ++episode) {
    robot.begin_episode({episode, qrecover::EpisodeMode::train});
    for (int step = 0; step < 200; ++step) {
      robot.command({0.2, step % 3 == 0 ? 0.3 : -0.2});
      robot.wait_for_tick();
      sum += robot.pose()->x;
    }
  }
  const AllocationCounts c = stop_counting();
  CHECK(robot.active_damage().latency_s == 1.0);  // the change happened
  CHECK(std::isfinite(sum));
  CHECK(c.allocations == 0);
  CHECK(c.deallocations == 0);
}

TEST_CASE("training and evaluating on the experiment path allocate nothing after warm-up") {
  // What `qrecover-sim experiment` runs: the CLI's Scenario, a trainer from with_trainer; best
  // on the realistic Magni exercises the prediction, the delayed reward and the count bonus.
  qrecover::sim::Scenario scenario;
  qrecover::LearnerConfig config = qrecover::presets::optimized();
  SECTION("optimized, ideal robot") {}
  SECTION("best, realistic Magni") {
    scenario.latency_s = 0.25;
    scenario.magni_limits = true;
    scenario.turn_noise_deg_s = 3.0;
    scenario.pose_noise_m = 0.005;
    scenario.motor_ratio = 0.9;
    config = qrecover::presets::best();
    config.latency_s = scenario.latency();
  }
  SECTION("best, realistic Magni, in a 5 cm lane: the shield predicts every command") {
    scenario.latency_s = 0.2;
    scenario.magni_limits = true;
    scenario.turn_noise_deg_s = 3.0;
    scenario.motor_ratio = 0.9;
    config = qrecover::presets::best();
    config.latency_s = scenario.latency();
    config.lane.half_width_m = 0.05;
  }
  bool change = false;
  int warm_up = 1;
  SECTION("best, the damage changes: detected, learning re-opened") {
    warm_up = 4;  // a table learnt, then the change
    scenario.bias_deg_s = -10.0;
    scenario.change_at_episode = 4;
    scenario.bias_after_deg_s = 12.0;
    config = qrecover::presets::best(scenario.latency());
    change = true;
  }
  qrecover::sim::SimRobot robot(scenario.sim_params(3));
  const qrecover::TrainerParams params =
      qrecover::trainer_params(config, scenario.episode_settings(false), 3);
  qrecover::with_trainer(config, params, [&](auto& trainer) {
    qrecover::EpisodeRecord record;
    const auto path = qrecover::sim::Scenario::path();
    for (int i = 0; i < warm_up; ++i) {
      trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record);
    }
    std::size_t steps = 0;
    start_counting();
    for (int i = 0; i < 5; ++i) {
      steps += trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record).steps;
      steps += trainer.run_episode(robot, path, qrecover::EpisodeMode::evaluate, record).steps;
    }
    const AllocationCounts c = stop_counting();
    CHECK(steps > 900);
    CHECK(record.summary.steps > 90);  // the last, greedy episode drove
    CHECK(c.allocations == 0);
    CHECK(c.deallocations == 0);
    CHECK((trainer.adaptation().detections() > 0) == change);
  });
}
