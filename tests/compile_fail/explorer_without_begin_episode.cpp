// Must NOT compile: the explorer has no begin_episode(), so the trainer cannot start an episode
// (the hook where schedules such as epsilon are evaluated).
#include <qrecover/qrecover.hpp>

#include <cstddef>
#include <optional>

namespace {
struct ExplorerWithoutBeginEpisode {
  void validate() const {}
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    return table.greedy_action(state, rng);
  }
};

struct Robot {
  std::optional<qrecover::Pose2D> pose() const { return qrecover::Pose2D{}; }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const qrecover::EpisodeStart&) { return true; }
};
}  // namespace

void train_once() {
  struct Mine : qrecover::DefaultComponents {
    using Explorer = ExplorerWithoutBeginEpisode;
  };
  qrecover::Trainer<Mine> trainer(qrecover::TrainerParams{});
  Robot robot;
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, qrecover::StraightLine::from_pose({}), qrecover::EpisodeMode::train,
                      record);
}
