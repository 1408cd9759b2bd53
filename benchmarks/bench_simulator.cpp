// The simulator's step and a full Trainer episode on it (built when the simulator model is).
#include "registry.hpp"

namespace qrbench {

void register_simulator_benchmarks() {}

}  // namespace qrbench
