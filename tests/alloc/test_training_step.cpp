// After warm-up, training steps allocate nothing: every global allocation function is replaced
// by a counting one, and 10,000 training steps through qrecover::Trainer must count zero, on a
// toy robot and on the simulator. A control section shows that the counter does count.
#include <qrecover/qrecover.hpp>
#include <qrecover_sim/sim_robot.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <vector>

namespace {

// Counted only between start_counting() and stop_counting(), so Catch2's own allocations
// elsewhere do not matter. Single-threaded test: plain counters suffice.
bool counting = false;
std::size_t allocations = 0;
std::size_t deallocations = 0;

void start_counting() {
  allocations = 0;
  deallocations = 0;
  counting = true;
}
void stop_counting() { counting = false; }

void* counted_alloc(std::size_t size, std::size_t alignment) noexcept {
  if (counting) {
    ++allocations;
  }
  if (size == 0) {
    size = 1;
  }
  if (alignment <= alignof(std::max_align_t)) {
    return std::malloc(size);
  }
  // aligned_alloc wants a size that is a multiple of the alignment.
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
}
void* counted_alloc_or_throw(std::size_t size, std::size_t alignment) {
  if (void* p = counted_alloc(size, alignment)) {
    return p;
  }
  throw std::bad_alloc();
}
void counted_free(void* p) noexcept {
  if (p != nullptr && counting) {
    ++deallocations;
  }
  std::free(p);
}

constexpr std::size_t plain = alignof(std::max_align_t);

/// Keeps the compiler from proving a pointer unused and eliding its allocation.
template <class T>
void escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
}

}  // namespace

// Every replaceable global allocation and deallocation function ([new.delete]).
void* operator new(std::size_t n) { return counted_alloc_or_throw(n, plain); }
void* operator new[](std::size_t n) { return counted_alloc_or_throw(n, plain); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, plain);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, plain);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  counted_free(p);
}

namespace {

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
  stop_counting();
  c.allocations = allocations;
  c.deallocations = deallocations;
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
  p.damage.latency_steps = 2;
  p.damage.turn_noise_rad_s = 0.02;
  p.damage.pose_noise_m = 0.005;
  p.random_start = true;
  p.seed = seed;
  return p;
}

}  // namespace

TEST_CASE("the counter counts every form of allocation in a control section") {
  start_counting();
  {
    int* volatile one = new int(1);
    delete one;
  }
  CHECK(allocations == 1);
  CHECK(deallocations == 1);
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
  }
  CHECK(allocations == 5);
  CHECK(deallocations == 5);
  {
    std::vector<double> v(100, 1.0);
    escape(v.data());
    auto owned = std::make_unique<std::string>(64, 'x');
    escape(owned.get());
  }
  stop_counting();
  CHECK(allocations == 8);  // vector buffer, unique_ptr's string, the string's buffer
  CHECK(deallocations == 8);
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
