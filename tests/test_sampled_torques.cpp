// The sampled outputs' element torques and states (doc/outputs.md, "Names"), checked against values derived
// from the CSV's own columns and the scene alone: every body's equation of motion J alpha = Te - sum g T
// holds for the whole element torques (spring + damper + friction); the friction part is +-T_f exactly
// while slipping and, while stuck, what the damper's body needs beyond its spring and damper (by hand from
// the scene's curve); the state codes agree with the twists and with the event list.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solver/bdf.hpp"
#include "output/output.hpp"

using namespace clunk;
using namespace clunk::cli;

namespace {

namespace fs = std::filesystem;

struct TempFile {
  std::string path;
  TempFile() {
    std::string tmpl = (fs::temp_directory_path() / "clunk-test-torques-XXXXXX").string();
    const int fd = ::mkstemp(tmpl.data());
    REQUIRE(fd >= 0);
    ::close(fd);
    fs::remove(tmpl);
    path = tmpl;
  }
  ~TempFile() { fs::remove(path); }
};

// The CSV's columns by name (its '#' lines skipped), every field read with strtod.
std::map<std::string, std::vector<double>> read_columns(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> cols;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("#")) continue;
    std::stringstream s(line);
    const bool header = names.empty();
    std::size_t i = 0;
    for (std::string f; std::getline(s, f, ','); ++i) {
      if (header) names.push_back(f);
      else cols[names.at(i)].push_back(std::strtod(f.c_str(), nullptr));
    }
    if (header)
      for (const std::string& n : names) cols[n];
  }
  return cols;
}

const std::vector<double>& col(const std::map<std::string, std::vector<double>>& c, const std::string& name) {
  const auto it = c.find(name);
  REQUIRE_MESSAGE(it != c.end(), "no column " << name);
  return it->second;
}

Scene driveline() { return load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml"); }

// The spring torque of a curve element in piece `label` at twist psi, by linear interpolation of the
// scene's points (the end pieces extended), the piece holding psi = 0 labelled 0.
double curve_torque(const SpringCurve& c, int label, double psi) {
  int zero = 0;
  while (zero + 2 < static_cast<int>(c.twist_rad.size()) && c.twist_rad[static_cast<std::size_t>(zero + 1)] <= 0.0) ++zero;
  const auto p = static_cast<std::size_t>(zero + label);
  REQUIRE(p + 1 < c.twist_rad.size());
  const double slope = (c.torque_N_m[p + 1] - c.torque_N_m[p]) / (c.twist_rad[p + 1] - c.twist_rad[p]);
  return c.torque_N_m[p] + slope * (psi - c.twist_rad[p]);
}

// Every body's equation of motion from the CSV's columns: J_i alpha_i = Te_i - sum_e g_ei T_e, T_e the
// column torque_<e>_N_m. Returns the largest residual relative to the row's rounding scale: its terms, and
// for each element the size of what its torque is computed from, k_max sum |g theta| + c_max sum |g omega|
// (a spring torque of a few N m is the difference of twists of many radians in a wound-up chain).
double worst_equation_of_motion(const Model& m, const std::map<std::string, std::vector<double>>& c) {
  double worst = 0.0;
  const std::size_t rows = col(c, "t_s").size();
  for (std::size_t r = 0; r < rows; ++r)
    for (int i = 0; i < m.n_inertias(); ++i) {
      const std::string& n = m.inertias()[static_cast<std::size_t>(i)].name;
      const double Ja = m.J()(i) * col(c, "alpha_" + n + "_rad_s2")[r], Te = col(c, "Te_" + n + "_N_m")[r];
      double rhs = Te, scale = std::abs(Te) + std::abs(Ja);
      for (int e = 0; e < m.n_elements(); ++e)
        for (const TwistTerm& g : m.terms(e))
          if (g.inertia == i) {
            const double T = col(c, "torque_" + m.element(e).name + "_N_m")[r];
            rhs -= g.gain * T;
            double k_max = 0.0, c_max = 0.0, theta = 0.0, omega = 0.0;
            for (const Piece& p : m.pieces(e)) {
              k_max = std::max(k_max, p.slope_N_m_per_rad);
              c_max = std::max(c_max, p.damping_N_m_s_per_rad);
            }
            for (const TwistTerm& h : m.terms(e)) {
              const std::string& nh = m.inertias()[static_cast<std::size_t>(h.inertia)].name;
              theta += std::abs(h.gain * col(c, "theta_" + nh + "_rad")[r]);
              omega += std::abs(h.gain * col(c, "omega_" + nh + "_rad_s")[r]);
            }
            scale += std::abs(g.gain) * (std::abs(T) + k_max * theta + c_max * omega);
          }
      worst = std::max(worst, std::abs(Ja - rhs) / std::max(scale, 1.0));
    }
  return worst;
}

}  // namespace

// The clutch damper of doc/scenes/driveline.toml (a curve with friction 15 N m between the engine and the
// gearbox input, sticking and slipping in the tip-in): before the torque columns included friction, the
// engine's equation of motion missed by exactly T_f wherever the damper slipped.
TEST_CASE("simulate CSV on the clutch-damper driveline: torques satisfy every body's equation of motion, friction +-T_f or what holds it") {
  const Scene sc = driveline();
  const Model& m = *sc.model;
  const Solution sol = simulate(sc);
  TempFile f;
  write_solution_csv(f.path, false, sol, 2000.0);
  const auto c = read_columns(f.path);
  const double eom = worst_equation_of_motion(m, c);
  MESSAGE("worst residual of J alpha = Te - sum g T relative to its rounding scale: " << eom);
  // The solver's accuracy, eps times the worst condition of a modal basis it used (SolverSummary); T_f =
  // 15 N m left out of the damper is ~1e-5 of the engine's scale.
  CHECK(eom < std::numeric_limits<double>::epsilon() * sol.summary().max_condition);

  const int d = *m.find_element("damper");
  const Element& el = m.element(d);
  REQUIRE(el.curve);
  const double Tf = el.friction_N_m, J = m.J()(el.a);
  const std::string& a = m.inertias()[static_cast<std::size_t>(el.a)].name;
  const std::string& b = m.inertias()[static_cast<std::size_t>(el.b)].name;
  const auto& fs = col(c, "friction_state_damper");
  const auto& part = col(c, "torque_damper_friction_N_m");
  const auto& whole = col(c, "torque_damper_N_m");
  std::size_t stuck = 0, slipping = 0;
  double worst_hold = 0.0;
  for (std::size_t r = 0; r < fs.size(); ++r) {
    // The engine has the damper alone: its equation of motion gives the damper's whole torque.
    const double need = col(c, "Te_" + a + "_N_m")[r] - J * col(c, "alpha_" + a + "_rad_s2")[r];
    const double psi = col(c, "psi_damper_rad")[r];
    const double psi_dot = col(c, "omega_" + a + "_rad_s")[r] - col(c, "omega_" + b + "_rad_s")[r];
    const double spring_damper = curve_torque(*el.curve, static_cast<int>(col(c, "state_damper")[r]), psi) + el.c_N_m_s_per_rad * psi_dot;
    CHECK(std::abs(whole[r] - need) <= 1e-9 * (std::abs(need) + std::abs(whole[r]) + 1.0));
    if (fs[r] != 0.0) {
      ++slipping;
      CHECK(part[r] == (fs[r] > 0 ? Tf : -Tf));
      CHECK(psi_dot * fs[r] >= 0.0);
    } else {
      ++stuck;
      CHECK(std::abs(part[r]) <= Tf * (1.0 + 1e-12));
      worst_hold = std::max(worst_hold, std::abs(part[r] - (need - spring_damper)));
    }
  }
  MESSAGE(stuck << " stuck rows, " << slipping << " slipping; worst stuck friction vs Te - J alpha - spring - damper: " << worst_hold);
  REQUIRE(stuck > 10);
  REQUIRE(slipping > 10);
  CHECK(worst_hold < 1e-7);

  // The state codes: the twist lies in the coded piece, and the codes are the event list replayed.
  const auto& t = col(c, "t_s");
  std::map<std::string, double> code;
  for (int e : m.nonlinear_elements()) code["state_" + m.element(e).name] = col(c, "state_" + m.element(e).name)[0];
  for (int e : m.friction_elements()) code["friction_state_" + m.element(e).name] = col(c, "friction_state_" + m.element(e).name)[0];
  std::size_t k = 0, replayed = 0;
  while (k < sol.events().size() && sol.events()[k].t_s <= t[0]) ++k;
  for (std::size_t r = 0; r < t.size(); ++r) {
    for (; k < sol.events().size() && sol.events()[k].t_s <= t[r]; ++k, ++replayed) {
      const Event& e = sol.events()[k];
      const std::string name = (e.friction ? "friction_state_" : "state_") + m.element(e.element).name;
      CHECK(code[name] == e.from);
      code[name] = e.to;
    }
    for (const auto& [name, value] : code) CHECK(col(c, name)[r] == value);
    for (int e : m.nonlinear_elements()) {
      const double psi = col(c, "psi_" + m.element(e).name + "_rad")[r];
      const auto s = static_cast<int>(col(c, "state_" + m.element(e).name)[r]);
      const std::vector<double>& bp = m.breakpoints(e);
      const auto lo = static_cast<std::size_t>(s - m.min_state(e));
      if (lo > 0) CHECK(psi >= bp[lo - 1] - 1e-9);
      if (lo < bp.size()) CHECK(psi <= bp[lo] + 1e-9);
    }
  }
  MESSAGE(replayed << " events replayed");
  CHECK(replayed > 20);
}

// The located BDF's CSV has the same columns; at its stored steps (where alpha is the right-hand side's,
// not an interpolation) the damper's friction torque is what the engine's equation of motion leaves beyond
// the spring and damper, +-T_f exactly while slipping, and its configuration is its event list replayed.
TEST_CASE("BDF CSV on the clutch-damper driveline: the exact solver's columns, friction torque by the equation of motion") {
  const Scene sc = driveline();
  const Model& m = *sc.model;
  BdfOptions o;
  o.events = BdfEvents::located;
  const double t_end = 0.3;
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, t_end, o);
  const int d = *m.find_element("damper");
  const Element& el = m.element(d);
  const double Tf = el.friction_N_m, J = m.J()(el.a);
  Configuration replay = *sc.initial_state().config;
  if (replay.friction.empty()) replay.friction.assign(replay.state.size(), kStick);
  std::size_t k = 0, stuck = 0, slipping = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < bd.times().size(); ++i) {
    const double t = bd.times()[i];
    for (; k < bd.events().size() && bd.events()[k].t_s <= t; ++k) {
      const Event& e = bd.events()[k];
      (e.friction ? replay.friction : replay.state)[static_cast<std::size_t>(e.element)] = e.to;
    }
    if (i + 1 < bd.times().size() && bd.times()[i + 1] == t) continue;  // the later of two points at one instant
    const Configuration cfg = bd.configuration_at(t);
    CHECK(cfg == replay);
    const State s = bd.state(t);
    const double Tfr = bd.friction_torque(d, t);
    const double need = sc.excitation.torque(t)(el.a) - J * s.alpha_rad_s2(el.a);
    const double held = need - m.element_torque(d, cfg.state[static_cast<std::size_t>(d)], s.theta_rad, s.omega_rad_s);
    const std::int8_t fs = Model::friction_state(cfg, d);
    if (fs != kStick) {
      ++slipping;
      CHECK(Tfr == (fs > 0 ? Tf : -Tf));
    } else {
      ++stuck;
      worst = std::max(worst, std::abs(Tfr - held));
    }
    CHECK(std::abs(bd.element_torque(d, t) - need) <= 1e-9 * (std::abs(need) + 100.0));
  }
  MESSAGE(stuck << " stuck steps, " << slipping << " slipping; worst stuck friction vs the equation of motion: " << worst);
  REQUIRE(stuck > 10);
  REQUIRE(slipping > 10);
  CHECK(worst < 1e-9 * 100.0);

  TempFile f;
  write_solution_csv(f.path, false, bd, 2000.0);
  const auto c = read_columns(f.path);
  CHECK(c.size() == sample_columns(m).size());
  for (const std::string& name : sample_columns(m)) CHECK(c.count(name) == 1);
  const auto& fs = col(c, "friction_state_damper");
  const auto& part = col(c, "torque_damper_friction_N_m");
  for (std::size_t r = 0; r < fs.size(); ++r) {
    if (fs[r] != 0.0) CHECK(part[r] == (fs[r] > 0 ? Tf : -Tf));
    else CHECK(std::abs(part[r]) <= Tf * (1.0 + 1e-9));
  }
}
