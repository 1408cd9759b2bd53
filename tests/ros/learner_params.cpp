// Prints the ROS parameter of every learner field (qrecover/config/learner_fields.hpp), one a
// line, followed by "str" for a field given by name (a kind) and "-" for any other:
// launch_fields.py writes and checks the launch files' blocks of learner fields from it, and
// launch_args_test.py checks that each reaches the node, as the parameters the node's sources
// name literally do.
#include <qrecover/config/learner_fields.hpp>

#include <cstdio>
#include <type_traits>

int main() {
  qrecover::for_each_learner_field([](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (f.name.param != nullptr) {
      std::printf("%s %s\n", f.name.param, std::is_enum_v<T> ? "str" : "-");
    }
  });
  return 0;
}
