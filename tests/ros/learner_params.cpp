// Prints the ROS parameter of every learner field (qrecover/config/learner_fields.hpp), one a
// line: launch_args_test.py checks that each is an argument of the launch files, as the
// parameters the node's sources name literally are.
#include <qrecover/config/learner_fields.hpp>

#include <cstdio>

int main() {
  qrecover::for_each_learner_field([](const auto& f) { std::printf("%s\n", f.name.param); });
  return 0;
}
