// Small models with closed-form answers, shared by the tests.
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "clunk/model/excitation.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/model.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk::test {

/// One inertia J on a spring k (damper c) to ground with total clearance delta.
inline std::shared_ptr<const Model> oscillator(double J, double k, double c, double delta, bool damper_in_gap = true) {
  return std::make_shared<const Model>(std::vector<Inertia>{{"J1", J}},
                                       std::vector<Element>{{"k1", 0, kGround, k, c, delta, damper_in_gap}});
}

/// A plain element (psi = theta_a - theta_b, or theta_a to ground) with spring k, damper c and Coulomb
/// friction T_f (N m; 0: none).
inline Element friction_element(const char* name, int a, int b, double k, double c, double friction) {
  Element e;
  e.name = name;
  e.a = a;
  e.b = b;
  e.k_N_m_per_rad = k;
  e.c_N_m_s_per_rad = c;
  e.friction_N_m = friction;
  return e;
}

inline Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

inline InitialState given(std::initializer_list<double> theta, std::initializer_list<double> omega) {
  return InitialState{vec(theta), vec(omega), std::nullopt};
}

inline SimulationOptions span(double t_end, double scan_step = 0.0) {
  SimulationOptions o;
  o.t_end_s = t_end;
  o.scan_step_s = scan_step;
  return o;
}

/// Runs a scene over its own time span.
inline Solution run_scene(const Scene& sc) {
  SimulationOptions o;
  o.t_begin_s = sc.t_begin_s;
  o.t_end_s = sc.t_end_s;
  return simulate(sc.model, sc.excitation, sc.initial_state(), o);
}

/// The paper scene with a different clearance at k23 (0 = linear).
inline Scene paper_with_delta23(double delta) {
  Scene sc = paper_scene();
  std::vector<Element> els = sc.model->elements();
  els[1].clearance_rad = delta;
  sc.model = std::make_shared<const Model>(sc.model->inertias(), els);
  return sc;
}

}  // namespace clunk::test
