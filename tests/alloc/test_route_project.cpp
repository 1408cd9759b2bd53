// Projecting onto a route allocates nothing: the per-step path of a robot driving one. Building
// the route may allocate; 10,000 projections through a tracker, and through Route::project,
// must count zero.
#include "support/qrecover_test/counting_allocator.hpp"

#include <qrecover/geometry/named_routes.hpp>
#include <qrecover/geometry/route.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <string_view>

TEST_CASE("Route projections allocate nothing") {
  for (const std::string_view name : qrecover::route_names) {
    CAPTURE(name);
    const qrecover::Route route = qrecover::named_route(name);
    qrecover::RouteTracker tracker(route);
    double sum = 0.0;
    qrecover_test::start_counting();
    for (int i = 0; i < 10000; ++i) {
      const double s = 0.002 * i;
      qrecover::Pose2D pose = route.pose_at(s);
      pose.x += 0.01 * std::sin(0.1 * i);
      sum += tracker.project(pose).cross_track + route.project(pose).progress;
    }
    const qrecover_test::AllocationCounts counts = qrecover_test::stop_counting();
    CHECK(counts.allocations == 0);
    CHECK(std::isfinite(sum));
  }
}
