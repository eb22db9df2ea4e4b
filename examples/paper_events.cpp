// Loads the embedded paper scene, simulates it with the exact solver and prints the event count.
#include <clunk/clunk.hpp>

#include <cstdio>
#include <exception>

int main() {
  try {
    const clunk::Scene scene = clunk::paper_scene();
    const clunk::Solution solution = clunk::simulate(scene);
    std::printf("%s: %zu events in %g <= t <= %g s\n", scene.name.c_str(), solution.events().size(), solution.t_begin(),
                solution.t_end());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_events: %s\n", e.what());
    return 1;
  }
}
