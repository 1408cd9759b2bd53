// Must NOT compile: the fix source has no restart(), so FusedRobot cannot start an episode
// again; the error names the missing member, under C++17 and C++20 alike.
#include <qrecover/qrecover.hpp>

#include <optional>

namespace {
struct Robot {
  std::optional<qrecover::Pose2D> pose() const { return qrecover::Pose2D{}; }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const qrecover::EpisodeStart&) { return true; }
};
struct FixesWithoutRestart {
  std::optional<qrecover::PoseFix> poll(double) { return std::nullopt; }
};
}  // namespace

void fuse() {
  Robot robot;
  FixesWithoutRestart fixes;
  qrecover::FusedRobot<Robot, FixesWithoutRestart> fused(robot, fixes, qrecover::FusionParams{});
  fused.wait_for_tick();
}
