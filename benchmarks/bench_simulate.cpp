// Speed of the exact solver on the paper's scene (0.5 s, every event, no output).
// Run: ./build/benchmarks/clunk_bench --benchmark_out=benchmarks/results/simulate.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include "clunk/model/modal.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"

namespace {

// A fresh workspace per run: includes the three spectral decompositions (the cost a one-off CLI run pays).
void BM_PaperScene_Cold(benchmark::State& state) {
  const clunk::Scene sc = clunk::paper_scene();
  const clunk::InitialState init = sc.initial_state();
  clunk::SimulationOptions opt;
  opt.t_end_s = sc.t_end_s;
  std::size_t events = 0;
  for (auto _ : state) {
    const clunk::Solution sol = clunk::simulate(sc.model, sc.excitation, init, opt);
    events = sol.events().size();
    benchmark::DoNotOptimize(events);
  }
  state.counters["events"] = static_cast<double>(events);
}
BENCHMARK(BM_PaperScene_Cold)->Unit(benchmark::kMillisecond);

// A reused workspace (decompositions cached), as in a map of many runs on one thread.
void BM_PaperScene_Warm(benchmark::State& state) {
  const clunk::Scene sc = clunk::paper_scene();
  const clunk::InitialState init = sc.initial_state();
  clunk::SimulationOptions opt;
  opt.t_end_s = sc.t_end_s;
  clunk::Workspace ws(*sc.model);
  for (auto _ : state) {
    const clunk::Solution sol = clunk::simulate(sc.model, sc.excitation, init, opt, &ws);
    benchmark::DoNotOptimize(sol.events().size());
  }
}
BENCHMARK(BM_PaperScene_Warm)->Unit(benchmark::kMillisecond);

void BM_Decomposition(benchmark::State& state) {
  const clunk::Scene sc = clunk::paper_scene();
  clunk::Configuration c = sc.model->all_contact();
  c.state[1] = 0;
  for (auto _ : state) {
    clunk::SpectralPropagator p(*sc.model, c, 1.0e4);
    benchmark::DoNotOptimize(p.max_rate());
  }
}
BENCHMARK(BM_Decomposition)->Unit(benchmark::kMicrosecond);

void BM_ModalAnalysis(benchmark::State& state) {
  const clunk::Scene sc = clunk::paper_scene();
  for (auto _ : state) benchmark::DoNotOptimize(clunk::analyse_modes(*sc.model, sc.model->all_contact()));
}
BENCHMARK(BM_ModalAnalysis)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
