// Short fixed-seed training runs on the simulator give, bit for bit, the tables that the code
// before issue 9 gave (with its epsilon cache, harmonic fast path, integer finiteness test and
// store-then-undo update). Expected values: this file's runs, compiled against commit 53eaff4
// (g++ 12.2, -O3 and -O0 gave the same) and printed; no value here comes from the new code.
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/explore/explorers.hpp>
#include <qrecover/learning/learning_rate.hpp>
#include <qrecover/learning/reward.hpp>
#include <qrecover/state/state_encoder.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>

#if __has_include(<qrecover_sim/sim.hpp>)  // built with the simulator examples
#include <qrecover_sim/sim.hpp>

namespace {

/// FNV-1a over every value's bits and every visit count, row by row.
template <class Table>
std::uint64_t fingerprint(const Table& t) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto mix = [&h](std::uint64_t word) {
    for (int i = 0; i < 8; ++i) {
      h = (h ^ ((word >> (8 * i)) & 0xFFU)) * 0x100000001b3ULL;
    }
  };
  for (std::size_t s = 0; s < t.states(); ++s) {
    for (std::size_t a = 0; a < t.actions(); ++a) {
      const double v = t.value(s, a);
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      mix(bits);
      mix(t.visits(s, a));
    }
  }
  return h;
}

qrecover::sim::SimParams sim_params(std::uint64_t seed) {
  qrecover::sim::SimParams p;
  p.damage.bias_rad_s = qrecover::deg_to_rad(-10.0);
  p.damage.turn_noise_rad_s = 0.02;
  p.damage.pose_noise_m = 0.003;
  p.random_start = true;
  p.seed = seed;
  return p;
}

struct Run {
  std::uint64_t fingerprint = 0;
  std::uint64_t total_visits = 0;
};

template <class TrainerT>
Run train(TrainerT trainer, std::uint64_t seed) {
  qrecover::sim::SimRobot robot(sim_params(seed));
  const qrecover::StraightLine path = robot.path();
  qrecover::EpisodeRecord record;
  for (int episode = 1; episode <= 12; ++episode) {
    trainer.run_episode(robot, path, qrecover::EpisodeMode::train, record);
    if (episode % 3 == 0) {  // evaluations draw from the same generator: they are covered too
      trainer.run_episode(robot, path, qrecover::EpisodeMode::evaluate, record);
    }
  }
  return {fingerprint(trainer.table()), trainer.table().total_visits()};
}

Run optimized(std::uint64_t seed) {
  return train(qrecover::presets::optimized_trainer(seed), seed);
}
// The old seed::basic_trainer lowered alpha every episode (the golden values are from it);
// presets::basic() lowers it every second one.
Run basic(std::uint64_t seed) {
  return train(qrecover::presets::BasicTrainer(
                   qrecover::trainer_params(qrecover::presets::basic(), {}, seed),
                   qrecover::seed_actions(), {}, qrecover::EpisodeDecayRate{0.5, 0.1, 0.1, 1}),
               seed);
}

Run epsilon_greedy(std::uint64_t seed) {
  using namespace qrecover;
  using Encoder = AngleAndPreviousActionState<SeedBinner, 9>;
  using T = Trainer<Components<SeedActionSet, EpsilonGreedyExplorer, VisitCountRate,
                               CombinedAngleReward, Encoder>>;
  TrainerParams p = trainer_params(presets::optimized(), {}, seed);
  return train(T(p, seed_actions(), EpsilonGreedyExplorer(EpsilonSchedule{0.6, 0.8, 0.05}),
                 VisitCountRate{0.7, 0.02}, CombinedAngleReward{}, Encoder(seed_binner(), 9)),
               seed);
}

}  // namespace

TEST_CASE("fixed seeds train the same tables as before the plain rewrite") {
  struct Expected {
    std::uint64_t seed;
    Run optimized, basic, epsilon_greedy;
  };
  // Least-visited + 1 / (1 + n); uniform + hand decay; epsilon-greedy + (1 + n)^-0.7 floored.
  const Expected expected[] = {
      {3,
       {0x7f985fca84ed0ec4ULL, 980},
       {0xb11492e8cb5ee994ULL, 1001},
       {0x3d0d0c2304f6a49fULL, 1128}},
      {8,
       {0x1893e2211ed77ae6ULL, 991},
       {0xfc4ba484ac766043ULL, 998},
       {0x8fea3d6e0cfaeb81ULL, 1128}},
  };
  for (const Expected& e : expected) {
    CAPTURE(e.seed);
    const Run o = optimized(e.seed);
    CHECK(o.fingerprint == e.optimized.fingerprint);
    CHECK(o.total_visits == e.optimized.total_visits);
    const Run b = basic(e.seed);
    CHECK(b.fingerprint == e.basic.fingerprint);
    CHECK(b.total_visits == e.basic.total_visits);
    const Run g = epsilon_greedy(e.seed);
    CHECK(g.fingerprint == e.epsilon_greedy.fingerprint);
    CHECK(g.total_visits == e.epsilon_greedy.total_visits);
  }
}
#endif
