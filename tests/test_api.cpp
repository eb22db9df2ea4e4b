// The scene-level API (clunk/clunk.hpp): simulate(Scene, overrides), simulation_options, the Trajectory
// interface shared by both solvers, compare_trajectories, and the embedded Section 5.3 scene.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "clunk/clunk.hpp"

using namespace clunk;

TEST_CASE("simulation_options takes the scene's span and applies only the overrides given") {
  Scene sc = paper_scene();
  sc.t_begin_s = 0.01;
  const SimulationOptions d = simulation_options(sc);
  CHECK(d.t_begin_s == 0.01);
  CHECK(d.t_end_s == 0.5);
  CHECK(d.max_scan_intervals == SimulationOptions{}.max_scan_intervals);
  SimulationOverrides ov;
  ov.t_end_s = 0.2;
  ov.max_scan_intervals = 1234;
  const SimulationOptions o = simulation_options(sc, ov);
  CHECK(o.t_end_s == 0.2);
  CHECK(o.max_scan_intervals == 1234);
  CHECK(o.event_time_tol_s == SimulationOptions{}.event_time_tol_s);
}

TEST_CASE("simulate(Scene) is the lower-level simulate on the scene's own settings") {
  const Scene sc = paper_scene();
  const Solution a = simulate(sc);
  const Solution b = simulate(sc.model, sc.excitation, sc.initial_state(), simulation_options(sc));
  REQUIRE(a.events().size() == 94);
  REQUIRE(b.events().size() == 94);
  for (std::size_t i = 0; i < a.events().size(); ++i) CHECK(a.events()[i].t_s == b.events()[i].t_s);
  CHECK(a.summary().unresolved_tangencies == 0);
  SimulationOverrides ov;
  ov.max_scan_intervals = 10;
  CHECK_THROWS_AS(simulate(sc, ov), NumericalError);
}

TEST_CASE("Solution and BdfSolution serve the same Trajectory interface") {
  Scene sc = paper_scene();
  sc.t_end_s = 0.1;
  const Solution ex = simulate(sc);
  BdfOptions bo;
  bo.events = BdfEvents::located;
  bo.rtol = 1e-8;
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, bo);
  const Trajectory& te = ex;
  const Trajectory& tb = bd;
  CHECK(te.t_begin() == 0.0);
  CHECK(tb.t_end() == doctest::Approx(0.1).epsilon(1e-12));
  CHECK(te.summary().solver == "exact");
  CHECK(tb.state(0.05).theta_rad.size() == 5);
  const TrajectoryComparison self = compare_trajectories(te, te, 1000.0);
  CHECK(self.events.same_sequence());
  CHECK(self.max_theta_error_rad == 0.0);
  const TrajectoryComparison c = compare_trajectories(te, tb, 1000.0);
  CHECK(c.events.reference == ex.events().size());
  CHECK(c.events.same_sequence());
  CHECK(c.events.max_time_error_s < 1e-5);
  CHECK(c.max_theta_error_rad > 0.0);
  CHECK(c.max_theta_error_rad < 1e-5);
}

TEST_CASE("the embedded two-clearance scene is doc/scenes/two-clearances.toml") {
  std::ifstream f(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/two-clearances.toml");
  std::stringstream text;
  text << f.rdbuf();
  CHECK(text.str() == two_clearances_scene_text());
  const Scene two = two_clearances_scene();
  CHECK(two.source == "<two clearances>");
  REQUIRE(two.model->clearance_elements().size() == 2);
  CHECK(two.model->element(3).clearance_rad == 0.005);
}

TEST_CASE("analysis_options: the scene's [metrics] defaults, in one home, with the overrides given") {
  // The paper scene names no [metrics] element or body: its first clearance is k23 (element 1, from J2 to
  // J3), whose `to` body is J3 (inertia 2); the window is tw1 = tw2 = 2 ms, the depth threshold 0.
  const Scene paper = paper_scene();
  const AnalysisOptions a = analysis_options(paper);
  CHECK(paper.model->element(a.impacts.element).name == "k23");
  CHECK(a.metrics.element == a.impacts.element);
  CHECK(paper.model->inertias()[static_cast<std::size_t>(a.metrics.body)].name == "J3");
  CHECK(a.metrics.window.tw1_s == 0.002);
  CHECK(a.metrics.window.tw2_s == 0.002);
  CHECK(a.impacts.min_depth_fraction == 0.0);
  // The driveline names both: gearbox and gb_out. An overridden element keeps the scene's body.
  const Scene dl = load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml");
  const AnalysisOptions d = analysis_options(dl);
  CHECK(dl.model->element(d.impacts.element).name == "gearbox");
  CHECK(dl.model->inertias()[static_cast<std::size_t>(d.metrics.body)].name == "gb_out");
  AnalysisOverrides o;
  o.element = *dl.model->find_element("final_drive");
  o.tw1_s = 0.005;
  o.min_depth_fraction = 0.1;
  const AnalysisOptions f = analysis_options(dl, o);
  CHECK(f.impacts.element == *o.element);
  CHECK(f.metrics.element == *o.element);
  CHECK(dl.model->inertias()[static_cast<std::size_t>(f.metrics.body)].name == "gb_out");
  CHECK(f.metrics.window.tw1_s == 0.005);
  CHECK(f.metrics.window.tw2_s == dl.metrics.tw2_s);
  CHECK(f.impacts.min_depth_fraction == 0.1);
  // Without a [metrics] body, an element's body is its `to` inertia, or its `from` where `to` is ground.
  Scene free_body = dl;
  free_body.metrics.body.reset();
  CHECK(free_body.model->inertias()[static_cast<std::size_t>(metric_body(free_body, *o.element))].name == "carrier");
  const int road = *dl.model->find_element("road");  // from vehicle to ground
  CHECK(free_body.model->inertias()[static_cast<std::size_t>(metric_body(free_body, road))].name == "vehicle");
  // A scene without a clearance has no metric element.
  const Scene plain = parse_scene("[[inertia]]\nname = \"J1\"\nJ = 1.0\n[[element]]\nname = \"k\"\nfrom = \"J1\"\n"
                                  "to = \"ground\"\nk = 10.0\n[excitation]\ntype = \"ramp\"\ninertia = \"J1\"\n"
                                  "Tm = 1.0\ndTm = -1.0\nta = 0.0\ntb = 0.1\n[time]\nt_end = 0.2\n",
                                  "no-clearance.toml");
  CHECK_THROWS_WITH_AS(metric_element(plain), doctest::Contains("the scene has no clearance element"), InputError);
}
