// The routes known by name, one place for the CLI, the experiment runner and the ROS nodes.
// Each starts at the origin heading +x (a robot's usual start pose):
//   line            the straight 4 m of the seed's protocol, open
//   square          the 4 m UMBmark square, counter-clockwise, turned in place at the corners
//   rounded-square  the same square with 0.5 m corner arcs; its lap starts where the arc of
//                   the corner at the origin ends, (0.5, 0)
//   figure-eight    two circles of 1 m radius meeting at the origin: the left one
//                   (counter-clockwise, centre (0, 1)), then the right one (centre (0, -1))
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/geometry/path_piece.hpp"
#include "qrecover/geometry/route.hpp"

#include <fmt/format.h>

#include <array>
#include <string_view>
#include <vector>

namespace qrecover {

inline constexpr std::array<std::string_view, 4> route_names = {"line", "square", "rounded-square",
                                                                "figure-eight"};

namespace detail {
inline Route square_route(double corner_radius_m) {
  const double side = 4.0;
  return Route::from_waypoints({{{0.0, 0.0}, corner_radius_m},
                                {{side, 0.0}, corner_radius_m},
                                {{side, side}, corner_radius_m},
                                {{0.0, side}, corner_radius_m},
                                {{0.0, 0.0}, corner_radius_m}});
}
}  // namespace detail

/// The route called `name` (one of route_names); InvalidParameter listing them otherwise.
inline Route named_route(std::string_view name) {
  if (name == route_names[0]) {
    return Route::from_waypoints({{{0.0, 0.0}, 0.0}, {{4.0, 0.0}, 0.0}});
  }
  if (name == route_names[1]) {
    return detail::square_route(0.0);
  }
  if (name == route_names[2]) {
    return detail::square_route(0.5);
  }
  if (name == route_names[3]) {
    const double radius = 1.0;
    return Route::from_pieces({PathPiece::arc({0.0, 0.0, 0.0}, radius, two_pi),
                               PathPiece::arc({0.0, 0.0, 0.0}, radius, -two_pi)},
                              true);
  }
  throw InvalidParameter(
      fmt::format("invalid parameter route = '{}': not a named route (the "
                  "names: {})",
                  name, fmt::join(route_names, ", ")));
}

}  // namespace qrecover
