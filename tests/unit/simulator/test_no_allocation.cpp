// The per-step path (command, wait_for_tick, pose) and episode resets allocate nothing.
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> allocations{0};
}  // namespace

// Counting replacements of the global allocation functions (this test executable only). All
// plain forms are replaced so that every new pairs with the matching delete (ASan checks it).
namespace {
void* counted_malloc(std::size_t size) noexcept {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* counted_or_throw(std::size_t size) {
  if (void* p = counted_malloc(size)) {
    return p;
  }
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_or_throw(size); }
void* operator new[](std::size_t size) { return counted_or_throw(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_malloc(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_malloc(size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

TEST_CASE("stepping a fully damaged, noisy, delayed, ramping robot allocates nothing") {
  qrecover::sim::SimParams p;
  p.robot.acceleration_limits = true;
  p.damage.bias_rad_s = -0.17;
  p.damage.motor_ratio = 0.9;
  p.damage.wheel_radius_scale = 0.98;
  p.damage.odom_yaw_drift_rad_per_m = 0.01;
  p.damage.latency_steps = 3;
  p.damage.turn_noise_rad_s = 0.02;
  p.damage.pose_noise_m = 0.005;
  p.change = qrecover::sim::DamageChange{2, p.damage};
  p.change->after.latency_steps = 5;
  p.random_start = true;
  qrecover::sim::SimRobot robot(p);

  {  // the counter sees allocations at all
    const long start = allocations.load();
    int* volatile probe = new int(1);
    delete probe;
    REQUIRE(allocations.load() == start + 1);
  }

  const long before = allocations.load();
  double sum = 0.0;
  for (std::size_t episode = 0; episode < 6; ++episode) {
    robot.begin_episode({episode, qrecover::EpisodeMode::train});
    for (int step = 0; step < 200; ++step) {
      robot.command({0.2, step % 3 == 0 ? 0.3 : -0.2});
      robot.wait_for_tick();
      sum += robot.pose()->x;
    }
  }
  const long during = allocations.load() - before;
  CHECK(robot.active_damage().latency_steps == 5);  // the change happened
  CHECK(std::isfinite(sum));
  CHECK(during == 0);
}
