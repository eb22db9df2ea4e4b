// Scene files: the embedded default, and one-line errors that name the file, the field and the reason.
#include <doctest/doctest.h>

#include <string>

#include "clunk/errors.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/scene/scene.hpp"

using namespace clunk;

namespace {
const std::string kBase = R"(
[[inertia]]
name = "A"
J = 0.1
[[inertia]]
name = "B"
J = 0.2
[[element]]
name = "kab"
from = "A"
to = "B"
k = 1000.0
c = 0.1
clearance = 0.001
[[element]]
name = "kb"
from = "B"
to = "ground"
k = 500.0
[excitation]
type = "ramp"
inertia = "A"
Tm = 10
dTm = -20
ta = 0.01
tb = 0.02
[time]
t_end = 0.1
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}
}  // namespace

TEST_CASE("the embedded paper scene has Fig. 2's parameters") {
  const Scene sc = paper_scene();
  const Model& m = *sc.model;
  REQUIRE(m.n_inertias() == 5);
  REQUIRE(m.n_elements() == 5);
  CHECK(m.J()(3) == 0.0158);
  CHECK(m.element(1).name == "k23");
  CHECK(m.element(1).clearance_rad == 0.001);
  CHECK(m.clearance_elements() == std::vector<int>{1});
  CHECK(m.element(4).b == kGround);
  REQUIRE(sc.ramp);
  CHECK(sc.ramp->Tm_N_m == 80.0);
  CHECK(sc.ramp->dTm_N_m == -80.0);
  CHECK(sc.t_end_s == 0.5);
  // eq 4
  CHECK(sc.excitation.torque(0.01)(0) == 80.0);
  CHECK(sc.excitation.torque(0.05)(0) == doctest::Approx(40.0).epsilon(1e-14));
  CHECK(sc.excitation.torque(0.2)(0) == 0.0);
}

TEST_CASE("a valid scene parses") {
  const Scene sc = parse_scene(kBase, "s.toml");
  CHECK(sc.model->n_inertias() == 2);
  CHECK(sc.ramp->dTm_N_m == -20.0);
}

TEST_CASE("bad scenes: one error naming file, field and reason") {
  struct Case {
    std::string from, to, message;
  };
  const Case cases[] = {
      {"k = 1000.0", "k = -1.0", "s.toml: element.kab.k: must be finite and >= 0, got -1"},
      {"J = 0.1", "J = 0.0", "s.toml: inertia.A.J: must be finite and > 0, got 0"},
      {"to = \"B\"", "to = \"C\"", "s.toml: element[1].to: names no inertia: 'C'"},
      {"clearance = 0.001", "clearence = 0.001", "s.toml: element[1].clearence: unknown key"},
      {"t_end = 0.1", "t_end = 0.0", "s.toml: time.t_end: must be greater than time.t_begin"},
      {"tb = 0.02", "tb = 0.005", "s.toml: excitation.tb: must be >= ta"},
      {"type = \"ramp\"", "type = \"sine\"", "s.toml: excitation.type: must be \"ramp\", \"table\" or \"file\", got \"sine\""},
      {"c = 0.1", "c = \"x\"", "s.toml: element[1].c: must be a number"},
      {"to = \"ground\"", "to = \"A\"",
       "s.toml: initial.type: static twist needs a grounded model: inertia 'A' has no path of springs (k > 0) to "
       "ground, so the linearised stiffness is singular"},
      {"name = \"kb\"", "name = \"kab\"", "s.toml: element[2].name: duplicate name 'kab'"},
      {"[[element]]\nname = \"kab\"", "[[inertia]]\nname = \"\"\nJ = 1\n[[element]]\nname = \"kab\"",
       "s.toml: inertia[3].name: must be 1-64 letters, digits, '_' or '-', starting with a letter or '_'"},
      {"[[element]]\nname = \"kab\"", "[[inertia]]\nname = \"ground\"\nJ = 1\n[[element]]\nname = \"kab\"",
       "s.toml: inertia[3].name: 'ground' is reserved"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.to);
    CHECK_THROWS_WITH_AS(parse_scene(replaced(c.from, c.to), "s.toml"), c.message.c_str(), InputError);
  }
  CHECK_THROWS_AS(parse_scene("[[inertia]\nname=", "broken.toml"), InputError);
  CHECK_THROWS_WITH_AS(load_scene("/nonexistent/x.toml"), "/nonexistent/x.toml: file: cannot be opened", InputError);
}

TEST_CASE("a table excitation and a given initial state") {
  std::string s = replaced("type = \"ramp\"\ninertia = \"A\"\nTm = 10\ndTm = -20\nta = 0.01\ntb = 0.02",
                           "type = \"table\"\ninertia = \"B\"\nt = [0.0, 0.01, 0.01, 0.03]\ntorque = [0, 0, 5, -5]");
  s += "\n[initial]\ntype = \"given\"\ntheta = [0.0, 0.0]\nomega = [1.0, 0.0]\n";
  const Scene sc = parse_scene(s, "t.toml");
  CHECK(!sc.ramp);
  CHECK(!sc.static_initial);
  CHECK(sc.excitation.torque(0.005)(1) == 0.0);
  CHECK(sc.excitation.torque(0.01)(1) == 5.0);  // right limit at the jump
  CHECK(sc.excitation.torque(0.02)(1) == doctest::Approx(0.0).epsilon(1e-14));
  CHECK(sc.initial_state().omega_rad_s(0) == 1.0);
}

TEST_CASE("table excitation errors name the TOML field: excitation.t[k], excitation[i].t[k]") {
  const std::string table = "type = \"table\"\ninertia = \"B\"\nt = [0.0, 0.01, 0.01, 0.01]\ntorque = [0, 0, 5, -5]";
  const std::string one = replaced("type = \"ramp\"\ninertia = \"A\"\nTm = 10\ndTm = -20\nta = 0.01\ntb = 0.02", table);
  CHECK_THROWS_WITH_AS(parse_scene(one, "t.toml"), "t.toml: excitation.t[4]: at most two breakpoints may share a time",
                       InputError);
  std::string two = replaced("[excitation]\ntype = \"ramp\"\ninertia = \"A\"\nTm = 10\ndTm = -20\nta = 0.01\ntb = 0.02",
                             "[[excitation]]\ntype = \"table\"\ninertia = \"A\"\nt = [0.0]\ntorque = [1.0]\n[[excitation]]\n" + table);
  CHECK_THROWS_WITH_AS(parse_scene(two, "t.toml"), "t.toml: excitation[2].t[4]: at most two breakpoints may share a time",
                       InputError);
}

TEST_CASE("a grounded model whose stiffnesses span too many orders of magnitude is told so") {
  // J1 -(1e9)- J2 -(1e-6)- ground: grounded, but the stiffness matrix is singular to working precision.
  const Model m({{"J1", 1.0}, {"J2", 1.0}}, {{"k12", 0, 1, 1e9, 0.0, 0.0, true}, {"k2", 1, kGround, 1e-6, 0.0, 0.0, true}},
                "m.toml");
  const Excitation x = Excitation::constant(0, 2, 1.0);
  CHECK_THROWS_WITH_AS(static_initial_state(m, x, 0.0, "m.toml"),
                       "m.toml: initial.type: static twist: the linearised stiffness is singular to working precision "
                       "although the model is grounded; the stiffnesses (1e-06 to 1e+09 N m/rad) "
                       "span too many orders of magnitude",
                       InputError);
}
