// CPU time of one spectral decomposition (SpectralPropagator's constructor) of a scene's configurations:
// the initial one and, alternately, the same with its first closed clearance opened (so both a fully
// engaged and a floating case are timed). Best and mean over the repetitions, process CPU time.
//   ./build/benchmarks/clunk_decompose_time SCENE.toml [REPETITIONS [automatic|dense|structured [automatic|eigen|lapack]]]
// (SpectralPropagator::Method; dense is the method of small models and of every model before dgeev).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "clunk/clunk.hpp"
#include "clunk/model/state_space.hpp"

namespace {
double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  setenv("OPENBLAS_NUM_THREADS", "1", 0);  // as the CLI (tools/clunk.cpp): no spinning worker in the CPU time
  if (argc < 2) {
    std::fprintf(stderr, "usage: clunk_decompose_time SCENE.toml [REPETITIONS [automatic|dense|structured [automatic|eigen|lapack]]]\n");
    return 2;
  }
  const clunk::Scene sc = clunk::load_scene(argv[1]);
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 10;
  const std::string how = argc > 3 ? argv[3] : "automatic";
  using M = clunk::SpectralPropagator::Method;
  const M method = how == "dense" ? M::dense : how == "structured" ? M::structured : M::automatic;
  using E = clunk::SpectralPropagator::Eigensolver;
  const std::string solver = argc > 4 ? argv[4] : "automatic";
  const E eigensolver = solver == "eigen" ? E::eigen : solver == "lapack" ? E::lapack : E::automatic;
  const clunk::Model& m = *sc.model;
  const clunk::Configuration base = sc.initial_state().config.value();
  const double w0 = clunk::velocity_scale(m);
  double best = 1e300, sum = 0.0;
  for (int r = 0; r < reps; ++r) {
    clunk::Configuration c = base;
    if (r % 2 == 1)
      for (auto& s : c.state)
        if (s != 0) {
          s = 0;
          break;
        }
    const double t0 = cpu_s();
    const clunk::SpectralPropagator p(m, c, w0, method, eigensolver);
    const double dt = cpu_s() - t0;
    best = std::min(best, dt);
    sum += dt;
  }
  std::printf("%d,%.3f,%.3f\n", m.n_inertias(), 1e3 * best, 1e3 * sum / reps);
  return 0;
}
