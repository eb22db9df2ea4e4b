// Speed of the exact solver on the paper's scene (0.5 s, every event, no output).
// Run: ./build/benchmarks/clunk_bench --benchmark_out=benchmarks/results/simulate.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/solver/bdf.hpp"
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

// The 45-case map M (eq 8): bare exact simulations, the full metric study, and the BDF at the paper's setting.
std::vector<clunk::Scene> map_cases() {
  const clunk::Scene base = clunk::paper_scene();
  std::vector<clunk::Scene> v;
  const clunk::MapGrid g = clunk::paper_map_grid();
  for (double Tm : g.Tm_N_m)
    for (double r : g.ratios) v.push_back(base.with_ramp(Tm, -r * Tm));
  return v;
}

void BM_Map_ExactBare(benchmark::State& state) {
  const auto cases = map_cases();
  clunk::SimulationOptions opt;
  opt.t_end_s = 0.5;
  for (auto _ : state) {
    clunk::Workspace ws(*cases.front().model);
    for (const clunk::Scene& sc : cases) {
      clunk::Solution sol = clunk::simulate(sc.model, sc.excitation, sc.initial_state(), opt, &ws);
      benchmark::DoNotOptimize(sol.events().size());
      ws.recycle(std::move(sol));  // as run_map does
    }
  }
}
BENCHMARK(BM_Map_ExactBare)->Unit(benchmark::kMillisecond);

void BM_Map_ExactWithMetrics(benchmark::State& state) {
  const clunk::Scene sc = clunk::paper_scene();
  clunk::MapOptions o;
  o.simulation.t_end_s = 0.5;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(clunk::run_map(sc, clunk::paper_map_grid(), o).cases.size());
}
BENCHMARK(BM_Map_ExactWithMetrics)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Map_BdfPaperSetting(benchmark::State& state) {
  const auto cases = map_cases();
  clunk::BdfOptions b;  // rtol 1e-3, atol 1e-6, hmax 4e-5 s, step-over: the paper's ODE15S setting
  for (auto _ : state)
    for (const clunk::Scene& sc : cases)
      benchmark::DoNotOptimize(clunk::simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.5, b).events().size());
}
BENCHMARK(BM_Map_BdfPaperSetting)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
