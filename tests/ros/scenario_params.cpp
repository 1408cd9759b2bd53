// Prints every scenario field the fake Magni reads as a parameter (qrecover_sim/scenario.hpp),
// one a line, tab-separated: the parameter, qrecover-sim's flag, the JSON key and the bounds.
// launch_args_test.py checks that each is an argument of the launch files and a row of
// docs/simulator.md's table, as the parameters the node's sources name literally are.
#include <qrecover_sim/scenario.hpp>

#include <cstdio>
#include <string>
#include <type_traits>

int main() {
  qrecover::sim::for_each_scenario_field([](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (f.name.param != nullptr) {
      const std::string bounds = std::is_same_v<T, bool> ? "true or false" : f.bounds.text();
      std::printf("%s\t%s\t%s\t%s\n", f.name.param, f.name.flag, f.name.json, bounds.c_str());
    }
  });
  return 0;
}
