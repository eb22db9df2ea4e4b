// Scene parameters by path (scene/parameters.hpp): every numeric value of a scene read and set by a path,
// the changed scene identical to the one a file with those values parses to, and one-line errors.
#include <doctest/doctest.h>

#include <string>
#include <utility>
#include <vector>

#include <fstream>
#include <sstream>

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

std::string error_of(const auto& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Two scenes hold the same values, bit for bit (including the initial state they ask for).
void check_same(const Scene& a, const Scene& b) {
  CHECK(a.source == b.source);
  CHECK(a.name == b.name);
  CHECK(a.reference == b.reference);
  REQUIRE(a.model->n_inertias() == b.model->n_inertias());
  REQUIRE(a.model->n_elements() == b.model->n_elements());
  for (int i = 0; i < a.model->n_inertias(); ++i) {
    CHECK(a.model->inertias()[static_cast<std::size_t>(i)].name == b.model->inertias()[static_cast<std::size_t>(i)].name);
    CHECK(a.model->J()(i) == b.model->J()(i));
  }
  for (int e = 0; e < a.model->n_elements(); ++e) {
    const Element &x = a.model->element(e), &y = b.model->element(e);
    CHECK(x.name == y.name);
    CHECK(x.a == y.a);
    CHECK(x.b == y.b);
    CHECK(x.k_N_m_per_rad == y.k_N_m_per_rad);
    CHECK(x.c_N_m_s_per_rad == y.c_N_m_s_per_rad);
    CHECK(x.clearance_rad == y.clearance_rad);
    CHECK(x.damper_in_gap == y.damper_in_gap);
  }
  REQUIRE(a.excitation.channels().size() == b.excitation.channels().size());
  for (std::size_t c = 0; c < a.excitation.channels().size(); ++c) {
    const TorqueChannel &x = a.excitation.channels()[c], &y = b.excitation.channels()[c];
    CHECK(x.inertia == y.inertia);
    REQUIRE(x.points.size() == y.points.size());
    for (std::size_t k = 0; k < x.points.size(); ++k) {
      CHECK(x.points[k].t_s == y.points[k].t_s);
      CHECK(x.points[k].torque_N_m == y.points[k].torque_N_m);
    }
  }
  REQUIRE(a.ramp.has_value() == b.ramp.has_value());
  if (a.ramp) {
    CHECK(a.ramp->inertia == b.ramp->inertia);
    CHECK(a.ramp->Tm_N_m == b.ramp->Tm_N_m);
    CHECK(a.ramp->dTm_N_m == b.ramp->dTm_N_m);
    CHECK(a.ramp->ta_s == b.ramp->ta_s);
    CHECK(a.ramp->tb_s == b.ramp->tb_s);
  }
  CHECK(a.excitation_ramps.size() == b.excitation_ramps.size());
  CHECK(a.static_initial == b.static_initial);
  CHECK(a.theta0_rad == b.theta0_rad);
  CHECK(a.omega0_rad_s == b.omega0_rad_s);
  CHECK(a.initial_state().theta_rad == b.initial_state().theta_rad);
  CHECK(a.initial_state().omega_rad_s == b.initial_state().omega_rad_s);
  CHECK(a.t_begin_s == b.t_begin_s);
  CHECK(a.t_end_s == b.t_end_s);
  CHECK(a.metrics.element == b.metrics.element);
  CHECK(a.metrics.body == b.metrics.body);
  CHECK(a.metrics.tw1_s == b.metrics.tw1_s);
  CHECK(a.metrics.tw2_s == b.metrics.tw2_s);
  CHECK(a.metrics.min_depth_fraction == b.metrics.min_depth_fraction);
  CHECK(a.map_Tm_N_m == b.map_Tm_N_m);
  CHECK(a.map_ratios == b.map_ratios);
}

void check_same_events(const Scene& a, const Scene& b) {
  const Solution sa = test::run_scene(a), sb = test::run_scene(b);
  REQUIRE(sa.events().size() == sb.events().size());
  CHECK(!sa.events().empty());
  for (std::size_t i = 0; i < sa.events().size(); ++i) {
    CHECK(sa.events()[i].t_s == sb.events()[i].t_s);
    CHECK(sa.events()[i].element == sb.events()[i].element);
    CHECK(sa.events()[i].from == sb.events()[i].from);
    CHECK(sa.events()[i].to == sb.events()[i].to);
  }
}

// doc/scenes/paper.toml, value by value, in file order (defaults where the file gives none).
const std::vector<std::pair<std::string, double>> kPaperValues = {
    {"inertia.J1.J", 0.2},         {"inertia.J2.J", 0.05},       {"inertia.J3.J", 0.008},
    {"inertia.J4.J", 0.0158},      {"inertia.J5.J", 0.05},       {"element.k12.k", 7180.0},
    {"element.k12.c", 0.15},       {"element.k12.clearance", 0}, {"element.k12.friction", 0},
    {"element.k12.ratio", 1.0},    {"element.k23.k", 323000.0},  {"element.k23.c", 0.1},
    {"element.k23.clearance", 0.001}, {"element.k23.friction", 0}, {"element.k23.ratio", 1.0},
    {"element.k34.k", 102000.0},   {"element.k34.c", 2.2},       {"element.k34.clearance", 0},
    {"element.k34.friction", 0},   {"element.k34.ratio", 1.0},   {"element.k45.k", 450000.0},
    {"element.k45.c", 3.5},        {"element.k45.clearance", 0}, {"element.k45.friction", 0},
    {"element.k45.ratio", 1.0},    {"element.k5.k", 1400.0},     {"element.k5.c", 2.95},
    {"element.k5.clearance", 0},   {"element.k5.friction", 0},   {"excitation.0.Tm", 80.0},
    {"excitation.0.dTm", -80.0},   {"excitation.0.ta", 0.025},   {"excitation.0.tb", 0.075},
    {"time.t_begin", 0.0},         {"time.t_end", 0.5},          {"metrics.tw1", 0.002},
    {"metrics.tw2", 0.002},        {"metrics.min_depth", 0.0},
};

// The paper's scene with the other kinds of paths: a ramp and a table channel, a given initial state, a
// damper that acts only in contact, a metrics body and a map.
std::string table_scene_text() {
  std::string s(paper_scene_text());
  s = replaced(s, "[excitation]", "[[excitation]]");
  s = replaced(s, "clearance = 0.001", "clearance = 0.001\ndamper_in_gap = false");
  s = replaced(s, "type = \"static\"   # eq 9-10",
               "type = \"given\"\ntheta = [0.0, 0.0, 0.0, 0.0, 0.001]\nomega = [1.0, 0.0, 0.0, 0.0, 0.0]");
  return s + R"(
[[excitation]]
type = "table"
inertia = "J5"
t = [0.0, 0.01, 0.02]
torque = [0.0, 5.0, -5.0]
[metrics]
body = "J2"
[map]
Tm = [10.0, 20.0]
ratio = [1.0]
)";
}

}  // namespace

TEST_CASE("parameter paths of the paper scene, in scene order, with the values of doc/scenes/paper.toml") {
  const Scene sc = paper_scene();
  std::vector<std::string> expected;
  for (const auto& [path, v] : kPaperValues) expected.push_back(path);
  CHECK(parameter_paths(sc) == expected);
  for (const auto& pv : kPaperValues) {
    CAPTURE(pv.first);  // (not a structured binding: clang 14 cannot capture one)
    CHECK(get_parameter(sc, pv.first) == pv.second);
  }
}

TEST_CASE("set then get round-trips every path; the other paths keep their values; the original is unchanged") {
  const Scene sc = paper_scene();
  for (const std::string& path : parameter_paths(sc)) {
    CAPTURE(path);
    const double v = get_parameter(sc, path);
    const double nv = v == 0.0 ? 0.0005 : 1.5 * v;
    const Scene changed = with_parameters(sc, {{path, nv}});
    CHECK(get_parameter(changed, path) == nv);
    for (const std::string& other : parameter_paths(sc))
      if (other != path) CHECK(get_parameter(changed, other) == get_parameter(sc, other));
  }
  check_same(with_parameters(sc, {}), sc);
  CHECK(get_parameter(sc, "element.k23.clearance") == 0.001);
  const Scene two = load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/two-clearances.toml");
  check_same(with_parameters(two, {}), two);
  CHECK(get_parameter(two, "element.k45.clearance") == 0.005);
}

TEST_CASE("element.k23.clearance = 0.002 is the scene file with clearance = 0.002, events bit for bit") {
  const Scene set = with_parameters(paper_scene(), {{"element.k23.clearance", 0.002}});
  const Scene file = parse_scene(replaced(std::string(paper_scene_text()), "clearance = 0.001", "clearance = 0.002"),
                                 paper_scene().source);
  check_same(set, file);
  check_same_events(set, file);
  CHECK(set.model->element(1).clearance_rad == 0.002);
}

TEST_CASE("a ramp value set keeps the ramp and the excitation consistent: excitation.0.Tm is Scene::with_ramp") {
  const Scene sc = paper_scene();
  check_same(with_parameters(sc, {{"excitation.0.Tm", 100.0}}), sc.with_ramp(100.0, -80.0));
  check_same(with_parameters(sc, {{"excitation.0.dTm", -120.0}, {"excitation.0.Tm", 120.0}}), sc.with_ramp(120.0, -120.0));
  // ta and tb move the ramp's breakpoints, and the static initial state follows t_begin and Tm.
  const Scene moved = with_parameters(sc, {{"excitation.0.tb", 0.3}, {"excitation.0.ta", 0.2}, {"time.t_begin", 0.01}});
  REQUIRE(moved.ramp);
  CHECK(moved.ramp->ta_s == 0.2);
  CHECK(moved.ramp->tb_s == 0.3);
  CHECK(moved.excitation.breakpoints() == std::vector<double>{0.2, 0.3});
  check_same(moved, parse_scene(replaced(replaced(replaced(std::string(paper_scene_text()), "\nta = 0.025\n", "\nta = 0.2\n"),
                                                  "\ntb = 0.075\n", "\ntb = 0.3\n"),
                                         "t_end = 0.5", "t_begin = 0.01\nt_end = 0.5"),
                                sc.source));
  // the scene that with_ramp made is read back through its new values
  CHECK(get_parameter(sc.with_ramp(60.0, -30.0), "excitation.0.dTm") == -30.0);
}

TEST_CASE("table channels, a given initial state and a map have paths too, and match their scene file") {
  const Scene sc = parse_scene(table_scene_text(), "t.toml");
  CHECK(compact_paths(parameter_paths(sc)) ==
        "inertia.{J1,J2,J3,J4,J5}.J, element.{k12,k23,k34,k45}.{k,c,clearance,friction,ratio}, element.k5.{k,c,clearance,friction}, excitation.0.{Tm,dTm,ta,tb}, "
        "excitation.1.{t,torque}.{0..2}, initial.{theta,omega}.{J1,J2,J3,J4,J5}, time.{t_begin,t_end}, "
        "metrics.{tw1,tw2,min_depth}, map.Tm.{0,1}, map.ratio.0");
  CHECK(get_parameter(sc, "excitation.1.torque.2") == -5.0);
  CHECK(get_parameter(sc, "excitation.0.dTm") == -80.0);
  CHECK(get_parameter(sc, "initial.omega.J1") == 1.0);
  CHECK(get_parameter(sc, "initial.theta.J5") == 0.001);
  CHECK(get_parameter(sc, "map.Tm.1") == 20.0);
  check_same(with_parameters(sc, {}), sc);
  const Scene set = with_parameters(sc, {{"excitation.1.t.2", 0.025}, {"excitation.0.Tm", 60.0}, {"initial.theta.J2", -0.002},
                                         {"map.ratio.0", 1.5}});
  std::string text = replaced(table_scene_text(), "t = [0.0, 0.01, 0.02]", "t = [0.0, 0.01, 0.025]");
  text = replaced(text, "Tm = 80.0", "Tm = 60.0");
  text = replaced(text, "theta = [0.0, 0.0,", "theta = [0.0, -0.002,");
  text = replaced(text, "ratio = [1.0]", "ratio = [1.5]");
  check_same(set, parse_scene(text, "t.toml"));
  check_same_events(set, parse_scene(text, "t.toml"));
  CHECK(error_of([&] { with_parameters(sc, {{"excitation.1.t.1", 0.03}}); }) ==
        "t.toml (--set): excitation.1.t.2: times must be non-decreasing (with excitation.1.t.1=0.029999999999999999)");
}

TEST_CASE("parameter errors: one line naming the scene (--set), the path and the reason") {
  const Scene sc = paper_scene();
  const std::string valid = "inertia.{J1,J2,J3,J4,J5}.J, element.{k12,k23,k34,k45}.{k,c,clearance,friction,ratio}, element.k5.{k,c,clearance,friction}, "
                            "excitation.0.{Tm,dTm,ta,tb}, time.{t_begin,t_end}, metrics.{tw1,tw2,min_depth,element,body}";
  CHECK(error_of([&] { get_parameter(sc, "element.k99.k"); }) ==
        "<paper scene> (--set): element.k99.k: unknown parameter path; valid paths: " + valid);
  CHECK(error_of([&] { with_parameters(sc, {{"initial.theta.J1", 0.0}}); }) ==
        "<paper scene> (--set): initial.theta.J1: unknown parameter path; valid paths: " + valid);
  CHECK(error_of([&] { with_parameters(sc, {{"element.k23.clearance", -0.001}}); }) ==
        "<paper scene> (--set): element.k23.clearance: must be finite and >= 0, got -0.001");
  CHECK(error_of([&] { with_parameters(sc, {{"excitation.0.tb", 0.01}}); }) ==
        "<paper scene> (--set): excitation.0.tb: must be >= ta");
  CHECK(error_of([&] { with_parameters(sc, {{"excitation.0.ta", 0.1}}); }) ==
        "<paper scene> (--set): excitation.0.tb: must be >= ta (with excitation.0.ta=0.10000000000000001)");
  CHECK(error_of([&] { with_parameters(sc, {{"time.t_end", 0.0}}); }) ==
        "<paper scene> (--set): time.t_end: must be greater than time.t_begin");
  CHECK(error_of([&] { with_parameters(sc, {{"inertia.J3.J", std::nan("")}}); }) ==
        "<paper scene> (--set): inertia.J3.J: must be finite");
  CHECK(error_of([&] { with_parameters(sc, {{"metrics.min_depth", 2.0}}); }) ==
        "<paper scene> (--set): metrics.min_depth: must be within [0, 1]");
}

TEST_CASE("assignments PATH=VALUE: strict numbers") {
  CHECK(parse_assignment("element.k23.k=1e5", "--set") == ParameterAssignment{"element.k23.k", 1e5});
  CHECK(parse_assignment("excitation.0.dTm=-80", "--set") == ParameterAssignment{"excitation.0.dTm", -80.0});
  CHECK(parse_assignment("time.t_end=+0.25", "--set") == ParameterAssignment{"time.t_end", 0.25});
  CHECK(error_of([] { parse_assignment("element.k23.k=1e5x", "--set"); }) ==
        "--set: element.k23.k: must be a number, got '1e5x'");
  CHECK(error_of([] { parse_assignment("=3", "--set"); }) == "--set: =3: expected PATH=VALUE, the path is empty");
  CHECK(error_of([] { parse_assignment("a.b", "--set"); }) == "--set: a.b: expected PATH=VALUE, got no '='");
  CHECK(error_of([] { parse_assignment("a=b=1", "--set"); }) == "--set: a: must be a number, got 'b=1'");
  CHECK(error_of([] { parse_assignment("a=", "--set"); }) == "--set: a: must be a number, got ''");
  CHECK(error_of([] { parse_assignment("a= 1", "--set"); }) == "--set: a: must be a number, got ' 1'");
  CHECK(error_of([] { parse_assignment("a=+-1", "--set"); }) == "--set: a: must be a number, got '+-1'");
  CHECK(error_of([] { parse_assignment("a=0x10", "--set"); }) == "--set: a: must be a number, got '0x10'");
  CHECK(error_of([] { parse_assignment("a=inf", "--set"); }) == "--set: a: must be finite, got 'inf'");
  CHECK(error_of([] { parse_assignment("a=nan", "--set"); }) == "--set: a: must be finite, got 'nan'");
  CHECK(error_of([] { parse_assignment("a=1e400", "--set"); }) == "--set: a: is beyond the range of a double, got '1e400'");
  CHECK(error_of([] { parse_assignment("a=1e-400", "--set"); }) == "--set: a: is beyond the range of a double, got '1e-400'");
}

TEST_CASE("metrics.element and metrics.body take names: the scene is the file with that [metrics] table") {
  std::ifstream f(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/two-clearances.toml");
  std::stringstream text;
  text << f.rdbuf();
  const Scene sc = parse_scene(text.str(), "two.toml");
  const Scene set = with_parameters(sc, {{"metrics.element", std::string("k45")}, {"metrics.body", std::string("J4")}});
  const Scene file = parse_scene(text.str() + "\n[metrics]\nelement = \"k45\"\nbody = \"J4\"\n", "two.toml");
  CHECK(scene_to_toml(set) == scene_to_toml(file));
  const AnalysisOptions an = analysis_options(set);
  CHECK(an.impacts.element == *sc.model->find_element("k45"));
  CHECK(an.metrics.body == *sc.model->find_inertia("J4"));
  CHECK(metric_element(sc) == *sc.model->find_element("k23"));  // the original keeps its first clearance
  // parsed from the command line, a name path keeps its text
  CHECK(parse_assignment("metrics.element=k45", "--set") == ParameterAssignment{"metrics.element", std::string("k45")});
  CHECK(error_of([] { parse_assignment("metrics.body=", "--set"); }) == "--set: metrics.body: takes a name, got nothing");
  CHECK(error_of([] { parse_assignment("metrics.body=J\x1b", "--set"); }) == "--set: metrics.body: a name holds no control character");
  // checked as the scene file's [metrics] is, and each path takes its kind of value
  CHECK(error_of([&] { with_parameters(sc, {{"metrics.element", std::string("k12")}}); }) ==
        "two.toml (--set): metrics.element: 'k12' has no clearance");
  CHECK(error_of([&] { with_parameters(sc, {{"metrics.element", std::string("k99")}}); }) ==
        "two.toml (--set): metrics.element: names no element: 'k99'");
  CHECK(error_of([&] { with_parameters(sc, {{"metrics.body", 2.0}}); }) == "two.toml (--set): metrics.body: takes a name, got the number 2");
  CHECK(error_of([&] { with_parameters(sc, {{"element.k23.k", std::string("stiff")}}); }) ==
        "two.toml (--set): element.k23.k: must be a number, got 'stiff'");
  CHECK(is_name_parameter_path("metrics.element"));
  CHECK_FALSE(is_name_parameter_path("metrics.tw1"));
}
