// Open-loop driving of the simulator in tests.
#pragma once

#include <qrecover_sim/sim_robot.hpp>

#include <catch2/catch.hpp>

namespace qrecover_test {

/// Holds the command (v, w) for `ticks` control periods.
inline void drive(qrecover::sim::SimRobot& robot, double v, double w, int ticks) {
  robot.command({v, w});
  for (int i = 0; i < ticks; ++i) {
    REQUIRE(robot.wait_for_tick());
  }
}

}  // namespace qrecover_test
