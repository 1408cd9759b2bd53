// Must NOT compile: the explorer's choose() is not const (it would change on every step, behind
// the trainer's back); refused under C++17 and C++20 alike, naming const.
#include <qrecover/qrecover.hpp>

#include <cstddef>

namespace {
struct ExplorerChoosingNonConst {
  std::size_t calls = 0;
  void validate() const {}
  void begin_episode(std::size_t) {}
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) {
    ++calls;
    return table.greedy_action(state, rng);
  }
};
}  // namespace

void build_trainer() {
  struct Mine : qrecover::DefaultComponents {
    using Explorer = ExplorerChoosingNonConst;
  };
  qrecover::Trainer<Mine> trainer(qrecover::TrainerParams{});
}
