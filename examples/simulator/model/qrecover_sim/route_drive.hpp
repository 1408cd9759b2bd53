// Driving a route in the simulator: the route a run names (a named route or a route file) and
// the library's RouteDriver around a SimRobot, which drives closed routes reset-free, lap after
// lap.
#pragma once

#include "qrecover_sim/scenario.hpp"
#include "qrecover_sim/shuttle.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include <qrecover/error.hpp>
#include <qrecover/geometry/named_routes.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/io/route_file.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/robot/route_driver.hpp>
#include <qrecover/robot/turn_in_place.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace qrecover::sim {

/// The simulator's robot on a route (qrecover/robot/route_driver.hpp): the corner's turn timed
/// as the simulator is (its period and latency), the truth followed along the route. `IO` is
/// what the learner drives: the SimRobot itself, or it seen through a localizer
/// (LocalizedSimRobot, whose pose is in the route's frame as the truth is).
template <class IO>
class BasicRouteRobot : public RouteDriver<IO> {
public:
  BasicRouteRobot(IO& io, SimRobot& sim, const Route& route, std::size_t evaluation_laps = 1,
                  bool gap_after_turn = true)
      : RouteDriver<IO>(following(io, sim, route), route,
                        params_for(sim.params(), evaluation_laps, gap_after_turn)) {}

private:
  static IO& following(IO& io, SimRobot& sim, const Route& route) {
    sim.follow(route);
    return io;
  }
  static RouteDriverParams params_for(const SimParams& p, std::size_t laps, bool gap) {
    require_parameter(laps >= 1, "--laps", laps, "must be >= 1");
    RouteDriverParams r;
    r.evaluation_laps = laps;
    r.gap_after_turn = gap;
    r.turn = with_robot_timing(r.turn, p);
    return r;
  }
};

/// The SimRobot on a route.
class RouteRobot : public BasicRouteRobot<SimRobot> {
public:
  RouteRobot(SimRobot& robot, const Route& route, std::size_t evaluation_laps = 1,
             bool gap_after_turn = true)
      : BasicRouteRobot<SimRobot>(robot, robot, route, evaluation_laps, gap_after_turn) {}
};

static_assert(check_robot_io<RouteRobot>());
static_assert(check_robot_io<BasicRouteRobot<LocalizedSimRobot>>());

/// Whether `Io` drives a route (and so has the route's metrics, RouteDriver::evaluation()).
template <class Io>
inline constexpr bool is_route_robot_v = std::is_base_of_v<RouteDriver<SimRobot>, Io> ||
                                         std::is_base_of_v<RouteDriver<LocalizedSimRobot>, Io>;

/// The route a scenario drives, loaded once for all its runs; none for the line.
inline std::optional<Route> scenario_route(const Scenario& scenario) {
  return scenario.drives_route() ? std::optional<Route>(io::load_route_or_named(scenario.route))
                                 : std::nullopt;
}

/// The simulator of one run placed at the start of `route` (none: the line's origin).
inline SimParams placed_at_start(SimParams p, const std::optional<Route>& route) {
  if (route) {
    p.start = route->start_pose();
  }
  return p;
}

/// Calls `fn(io, path)` with what a run of `scenario` drives on `robot`: the route through a
/// BasicRouteRobot, the shuttle's legs, or the line (the route and the line with localization
/// through the fused pose seeded by `localization_seed`).
/// `gap_after_turn`: RouteRobot's (a learner's run; a PI drives through).
template <class Fn>
decltype(auto) drive_scenario(SimRobot& robot, const Scenario& scenario,
                              const std::optional<Route>& route, std::uint64_t localization_seed,
                              Fn&& fn, bool gap_after_turn = true) {
  if (route) {
    return with_pose_source(robot, scenario, localization_seed, [&](auto& pose_source) {
      BasicRouteRobot<std::decay_t<decltype(pose_source)>> io(pose_source, robot, *route,
                                                              scenario.laps, gap_after_turn);
      return fn(io, io.path());
    });
  }
  if (scenario.shuttle) {
    ShuttleRobot io(robot, TurnInPlaceParams{});
    return fn(io, io.path());
  }
  return with_pose_source(robot, scenario, localization_seed,
                          [&](auto& io) { return fn(io, Scenario::path()); });
}

}  // namespace qrecover::sim
