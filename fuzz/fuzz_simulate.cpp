// libFuzzer target: bytes -> parse_scene -> a short exact simulation (the first clearance's gap depths
// measured by its scan, SimulationOptions::visit_depth_element). The run is capped so that every input
// takes well under a second under the sanitizers: models of at most 16 inertias, at most 0.05 s and about 30
// periods of the fastest linearised mode of simulated time, at most 200 contact changes (fewer above 6
// inertias, see below) and 1e5 scan intervals. InputError and NumericalError (event storm, ill-conditioning,
// a non-finite state) are expected outcomes; anything else is a finding.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "clunk/errors.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const clunk::Scene sc = clunk::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
    if (sc.model->n_inertias() > 16) return 0;  // each new contact state costs an O(n^3) decomposition
    clunk::Workspace ws(*sc.model);
    double span = std::min(sc.t_end_s - sc.t_begin_s, 0.05);
    if (ws.w0() > 0.0 && std::isfinite(ws.w0())) span = std::min(span, 200.0 / ws.w0());
    clunk::SimulationOptions opt;
    opt.t_begin_s = sc.t_begin_s;
    opt.t_end_s = sc.t_begin_s + span;
    // Each event can enter a contact state not met before, and so cost a decomposition (with friction, about
    // 1.6 per event). Their cost, not the scan, bounds a run: under the sanitizers about 3.4 ms for 8 inertias
    // and 19 ms for 16 (a chain with lash in every element). The cap shrinks as 1/n^2 to keep every input
    // under about 0.5 s here, a tenth of the fuzzer's 5 s timeout on a machine 1.6x slower.
    const int n = sc.model->n_inertias();
    opt.max_events = static_cast<std::size_t>(std::clamp(200 * 36 / (n * n), 12, 200));
    opt.max_scan_intervals = 100000;
    // The gap visits of the first clearance measured by the scan, as a map or a sweep runs it.
    const auto& clearances = sc.model->clearance_elements();
    if (!clearances.empty()) opt.visit_depth_element = clearances.front();
    (void)clunk::simulate(sc.model, sc.excitation, sc.initial_state(), opt, &ws);
  } catch (const clunk::InputError&) {
  } catch (const clunk::NumericalError&) {
  }
  return 0;
}
