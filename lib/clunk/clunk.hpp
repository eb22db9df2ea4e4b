// clunk: exact event-driven simulation of torsional systems with clearances. The umbrella header of the
// public API (doc/design.md, "Public API"):
//
//   Scene sc = clunk::load_scene("drive.toml");           // or clunk::paper_scene()
//   sc = clunk::with_parameters(sc, {{"element.k23.clearance", 0.002}});
//   const clunk::Solution sol = clunk::simulate(sc);      // the exact solver
//   for (const clunk::Event& e : sol.events()) ...        // sol.state(t), sol.summary()
//
// The BDF cross-check (simulate_bdf) returns a BdfSolution; both are Trajectory, which compare_trajectories
// and the studies take. Find the package with find_package(clunk) and link clunk::clunk.
#pragma once

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/nvh.hpp"
#include "clunk/metrics/sampled_signal.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/model/excitation.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/model/model.hpp"
#include "clunk/model/state_space.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solution/solution.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/solver/simulate.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "clunk/studies/convergence.hpp"
#include "clunk/studies/clearance_location.hpp"
#include "clunk/studies/friction.hpp"
#include "clunk/studies/stability.hpp"
#include "clunk/studies/zero_crossing.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/sha256.hpp"
#include "clunk/version.hpp"
