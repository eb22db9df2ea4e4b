#include "clunk/studies/stability.hpp"

#include <cmath>
#include <cstdio>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"

namespace clunk {
namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// The paper's scene with k23 scaled, its clearance set and every damper scaled, through the parameter paths
// (so the static initial state follows, exactly as a scene file with those values).
StabilityScene paper_variant(const std::string& name, const std::string& what, double k23_factor, double delta,
                             double c_factor, double t_end) {
  const Scene paper = paper_scene();
  std::vector<ParameterAssignment> set{{"element.k23.k", get_parameter(paper, "element.k23.k") * k23_factor},
                                                  {"element.k23.clearance", delta},
                                                  {"time.t_end", t_end}};
  for (const Element& e : paper.model->elements())
    set.emplace_back("element." + e.name + ".c", e.c_N_m_s_per_rad * c_factor);
  Scene sc = with_parameters(paper, set);
  sc.source = "<stability: " + name + ">";
  sc.name = name;
  return {name, what, sc};
}

// A scene built in code: the model, one excitation, a given initial state, 0 <= t <= t_end.
StabilityScene given_scene(const std::string& name, const std::string& what, std::shared_ptr<const Model> model,
                           Excitation excitation, Eigen::VectorXd theta0, Eigen::VectorXd omega0, double t_end) {
  Scene sc;
  sc.source = "<stability: " + name + ">";
  sc.name = name;
  sc.model = std::move(model);
  sc.excitation = std::move(excitation);
  sc.static_initial = false;
  sc.theta0_rad = std::move(theta0);
  sc.omega0_rad_s = std::move(omega0);
  sc.t_begin_s = 0.0;
  sc.t_end_s = t_end;
  return {name, what, sc};
}

}  // namespace

std::vector<StabilityScene> stability_scenes() {
  std::vector<StabilityScene> s;
  s.push_back(paper_variant("paper", "the paper's scene M3,5 (reference case)", 1.0, 1e-3, 1.0, 0.5));
  s.push_back(paper_variant("stiff-contact", "k23 x 1000 (mesh mode ~ 30 kHz)", 1e3, 1e-3, 1.0, 0.3));
  s.push_back(paper_variant("soft-contact", "k23 / 1000", 1e-3, 1e-3, 1.0, 0.5));
  s.push_back(paper_variant("tiny-clearance", "delta23 = 1e-7 rad", 1.0, 1e-7, 1.0, 0.5));
  s.push_back(paper_variant("no-clearance", "delta23 = 0 (linear)", 1.0, 0.0, 1.0, 0.5));
  s.push_back(paper_variant("low-damping", "every damper / 100: a long rattle of rapid impacts", 1.0, 1e-3, 0.01, 0.5));
  s.push_back(paper_variant("long-run", "the paper's scene over 10 s (energy drift)", 1.0, 1e-3, 1.0, 10.0));
  {
    auto m = std::make_shared<const Model>(std::vector<Inertia>{{"J1", 1.0}},
                                           std::vector<Element>{{"k1", 0, kGround, 1e4, 0.0, 1.0, true}});
    s.push_back(given_scene("grazing", "psi reaches delta/2 tangentially (touch at t = 1 s)", m, Excitation::constant(0, 1, -1.0),
                            vec({0.0}), vec({1.0}), 2.0));
    s.push_back(given_scene("near-grazing", "peak 2e-9 rad short of delta/2: no impact", m, Excitation::constant(0, 1, -1.0),
                            vec({0.0}), vec({std::sqrt(1.0 - 4e-9)}), 2.0));
    s.push_back(given_scene("shallow-impact", "peak 2e-9 rad beyond delta/2: one brief contact", m,
                            Excitation::constant(0, 1, -1.0), vec({0.0}), vec({std::sqrt(1.0 + 4e-9)}), 2.0));
  }
  {
    auto m = std::make_shared<const Model>(
        std::vector<Inertia>{{"J1", 0.2}, {"J2", 0.05}, {"J3", 0.008}},
        std::vector<Element>{{"k12", 0, 1, 7180.0, 0.15, 0.0}, {"k23", 1, 2, 3.23e5, 0.1, 1.0, false}, {"k3", 2, kGround, 1e4, 1.0, 0.0}});
    s.push_back(given_scene("free-free", "J1-J2 accelerating freely in a wide gap under a ramp", m,
                            Excitation({TorqueChannel{0, {{0.0, 2.0}, {0.2, 8.0}}}}, 3), vec({0, 0, 0}), vec({0, 0, 0}), 0.2));
  }
  {
    auto m = std::make_shared<const Model>(std::vector<Inertia>{{"J1", 0.01}},
                                           std::vector<Element>{{"k1", 0, kGround, 4e4, 0.0, 1e-3, true}});
    s.push_back(given_scene("corner-crossing", "a torque step exactly at the crossing time", m,
                            Excitation({TorqueChannel{0, {{1e-3, 0.0}, {1e-3, 3.0}}}}, 1), vec({0.0}), vec({0.5}), 0.02));
  }
  {
    auto m = std::make_shared<const Model>(std::vector<Inertia>{{"a", 0.01}, {"b", 0.01}},
                                           std::vector<Element>{{"ka", 0, kGround, 4e4, 0.0, 2e-3}, {"kb", 1, kGround, 4e4, 0.0, 2e-3}});
    s.push_back(given_scene("simultaneous", "two clearances switching at the same instant", m, Excitation({}, 2), vec({0, 0}),
                            vec({0.7, 0.7}), 0.02));
  }
  {
    // The Coulomb oscillator (tests/test_friction.cpp): turns every pi/omega = 9.93 ms, 2 T_f/k = 2 mrad
    // nearer to 0, and sticks for good at 49.67 ms at -0.5 mrad, where k |psi| = 0.5 N m < T_f.
    Element e{"k1", 0, kGround, 1000.0, 0.0};
    e.friction_N_m = 1.0;
    auto m = std::make_shared<const Model>(std::vector<Inertia>{{"J1", 0.01}}, std::vector<Element>{e});
    s.push_back(given_scene("coulomb-stick", "Coulomb friction: slip, four turns, stuck for good at 49.67 ms (1.3 ms of stick)",
                            m, Excitation::constant(0, 1, 0.0), vec({0.0105}), vec({0.0}), 0.051));
  }
  return s;
}

std::vector<StabilityOutcome> run_stability_matrix(std::size_t max_bdf_steps) {
  std::vector<StabilityOutcome> out;
  for (const StabilityScene& st : stability_scenes()) {
    const Scene& sc = st.scene;
    const Solution ex = simulate(sc);
    StabilityOutcome e;
    e.scene = st.name;
    e.method = "exact";
    e.events = ex.events().size();
    e.wall_time_s = ex.summary().wall_time_s;
    const EnergyBalance b = energy_balance(ex);
    const double scale = std::max({std::abs(b.work_in_J), b.dissipated_J, b.kinetic_begin_J + b.potential_begin_J, 1e-300});
    e.energy_residual_rel = std::abs(b.residual_J()) / scale;
    e.verdict = "reference";
    out.push_back(e);
    for (BdfEvents mode : {BdfEvents::step_over, BdfEvents::located}) {
      StabilityOutcome r;
      r.scene = st.name;
      r.method = mode == BdfEvents::step_over ? "bdf step-over" : "bdf located";
      BdfOptions bo;
      bo.events = mode;
      bo.max_steps = max_bdf_steps;
      try {
        const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, bo);
        const TrajectoryComparison tc = compare_trajectories(ex, bd, 1e4);
        const EventComparison& c = tc.events;
        r.events = c.other;
        r.missing = c.missing;
        r.spurious = c.spurious;
        r.worst_event_error_s = c.max_time_error_s;
        r.max_theta_error_rad = tc.max_theta_error_rad;
        r.wall_time_s = bd.summary().wall_time_s;
        r.steps = bd.statistics().steps;
        r.friction_sign_changes = bd.statistics().friction_sign_changes;
        const char* what = sc.model->friction_elements().empty() ? "impacts" : "events";
        char buf[160];
        if (c.missing || c.spurious) std::snprintf(buf, sizeof buf, "%zu missed, %zu spurious %s", c.missing, c.spurious, what);
        else if (c.max_time_error_s > 1e-5) std::snprintf(buf, sizeof buf, "event times off by up to %.1e s", c.max_time_error_s);
        else std::snprintf(buf, sizeof buf, "ok (events within %.1e s)", c.max_time_error_s);
        r.verdict = buf;
        if (r.friction_sign_changes > 0) {
          // The step-over's chatter: the friction torque's sign flips between evaluations.
          std::snprintf(buf, sizeof buf, "; friction torque flipped %zu times in %zu steps", r.friction_sign_changes, r.steps);
          r.verdict += buf;
        }
      } catch (const std::exception& ex2) {
        r.failed = true;
        r.failure = ex2.what();
        r.verdict = std::string("failed: ") + ex2.what();
      }
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace clunk
