// The simulator's step (command, tick, pose) and a full training episode of qrecover::Trainer
// on the simulator, reported per step. Built when the simulator model is.
#include "registry.hpp"

#if defined(QRECOVER_BENCH_SIMULATOR)

#include <qrecover/qrecover.hpp>
#include <qrecover_sim/sim_robot.hpp>

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <memory>

namespace qrbench {
namespace {

constexpr std::uint64_t kSimSeed = 31;
constexpr std::size_t kTicksPerEpisode = 256;

/// Turn-rate damage, latency and noise: every part of the model's step is exercised.
qrecover::sim::SimParams damaged_sim() {
  qrecover::sim::SimParams p;
  p.damage.bias_rad_s = qrecover::deg_to_rad(-10.0);
  p.damage.motor_ratio = 0.95;
  p.damage.latency_s = p.period_s;
  p.damage.turn_noise_rad_s = 0.01;
  p.damage.pose_noise_m = 0.002;
  p.random_start = true;
  p.seed = kSimSeed;
  return p;
}

/// Drives the robot through the seed's turn rates in turn; returns the sum of reported x.
struct SimDriver {
  qrecover::sim::SimRobot robot{damaged_sim()};
  qrecover::SeedActionSet actions = qrecover::seed_actions();
  std::size_t tick = 0;
  std::size_t episode = 0;
  double sum_x = 0.0;

  void step() {
    if (tick % kTicksPerEpisode == 0) {
      robot.begin_episode({episode++, qrecover::EpisodeMode::train});
    }
    robot.command(actions[tick % actions.size()]);
    robot.wait_for_tick();
    sum_x += robot.pose()->x;
    ++tick;
  }
};

void BM_SimStep(benchmark::State& state) {
  auto driver = std::make_unique<SimDriver>();
  benchmark::DoNotOptimize(driver.get());
  for (auto _ : state) {
    driver->step();
    benchmark::ClobberMemory();
  }
  // The same ticks again, untimed: the timed robot must have ended in the same place.
  auto replay = std::make_unique<SimDriver>();
  while (replay->tick < driver->tick) {
    replay->step();
  }
  const auto& a = driver->robot.true_pose();
  const auto& b = replay->robot.true_pose();
  report_verified(state,
                  driver->tick == static_cast<std::size_t>(state.iterations()) &&
                      driver->sum_x == replay->sum_x && a.x == b.x && a.y == b.y && a.yaw == b.yaw,
                  "simulator state differs from the replay");
  state.SetItemsProcessed(state.iterations());
}

/// The seed's optimised trainer on the damaged simulator, without step records.
struct TrainingRun {
  qrecover::sim::SimRobot robot{damaged_sim()};
  qrecover::StraightLine path = robot.path();
  qrecover::presets::OptimizedTrainer trainer{params(), qrecover::seed_actions(),
                                              qrecover::LeastVisitedExplorer{},
                                              qrecover::VisitCountRate{}};
  qrecover::EpisodeRecord record;
  std::size_t steps = 0;

  static qrecover::TrainerParams params() {
    qrecover::TrainerParams p =
        qrecover::trainer_params(qrecover::presets::optimized(), {}, kSimSeed);
    p.record_steps = false;
    return p;
  }
  void episode() {
    steps += trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record).steps;
  }
};

void BM_TrainerEpisodeStep(benchmark::State& state) {
  auto run = std::make_unique<TrainingRun>();
  benchmark::DoNotOptimize(run.get());
  std::size_t episodes = 0;
  for (auto _ : state) {
    run->episode();
    ++episodes;
    benchmark::ClobberMemory();
  }
  auto replay = std::make_unique<TrainingRun>();
  for (std::size_t i = 0; i < episodes; ++i) {
    replay->episode();
  }
  const auto& t = run->trainer.table();
  const auto& r = replay->trainer.table();
  report_verified(state,
                  run->steps == replay->steps && t.values() == r.values() &&
                      t.visit_counts() == r.visit_counts() && t.total_visits() > 0,
                  "trained table differs from the replay");
  // Per step, not per episode: episodes end at the goal or the step cap.
  state.counters["steps_per_episode"] =
      static_cast<double>(run->steps) / static_cast<double>(episodes);
  state.counters["time_per_step"] = benchmark::Counter(
      static_cast<double>(run->steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(static_cast<std::int64_t>(run->steps));
}

}  // namespace

void register_simulator_benchmarks() {
  benchmark::RegisterBenchmark("BM_SimStep", BM_SimStep);
  benchmark::RegisterBenchmark("BM_TrainerEpisodeStep/sim/least_visited", BM_TrainerEpisodeStep);
}

}  // namespace qrbench

#else

namespace qrbench {
void register_simulator_benchmarks() {}
}  // namespace qrbench

#endif
