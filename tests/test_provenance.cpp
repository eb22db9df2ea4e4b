// Provenance: the SHA-256 implementation against the FIPS 180-2 examples, and scene_to_toml's text parsing
// back to the same scene, value for value, for every stored scene and for random parameter values.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/studies/stability.hpp"
#include "clunk/util/sha256.hpp"
#include "clunk/version.hpp"

using namespace clunk;

TEST_CASE("sha256_hex: the FIPS 180-2 examples") {
  // FIPS 180-2, Appendix B.1-B.3 (one block, two blocks, one million 'a').
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // The empty string, and lengths around the padding boundary (55, 56, 64 bytes), against `sha256sum`.
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex(std::string(55, 'a')) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha256_hex(std::string(56, 'a')) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha256_hex(std::string(64, 'a')) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST_CASE("version and git commit are recorded by the build") {
  CHECK(version() == "0.1.0");
  CHECK(!git_commit().empty());
}

namespace {

// Bitwise equality of doubles (so -0 and 0 differ, and NaN is never equal to itself here).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_same_scene(const Scene& a, const Scene& b) {
  CHECK(a.name == b.name);
  CHECK(a.reference == b.reference);
  const Model &ma = *a.model, &mb = *b.model;
  REQUIRE(ma.inertias().size() == mb.inertias().size());
  for (std::size_t i = 0; i < ma.inertias().size(); ++i) {
    CHECK(ma.inertias()[i].name == mb.inertias()[i].name);
    CHECK(same(ma.inertias()[i].J_kg_m2, mb.inertias()[i].J_kg_m2));
  }
  REQUIRE(ma.elements().size() == mb.elements().size());
  for (std::size_t i = 0; i < ma.elements().size(); ++i) {
    const Element &x = ma.elements()[i], &y = mb.elements()[i];
    CHECK(x.name == y.name);
    CHECK(x.a == y.a);
    CHECK(x.b == y.b);
    CHECK(same(x.k_N_m_per_rad, y.k_N_m_per_rad));
    CHECK(same(x.c_N_m_s_per_rad, y.c_N_m_s_per_rad));
    CHECK(same(x.clearance_rad, y.clearance_rad));
    CHECK(x.damper_in_gap == y.damper_in_gap);
    CHECK(same(x.ratio, y.ratio));
    REQUIRE(x.twist.size() == y.twist.size());
    for (std::size_t j = 0; j < x.twist.size(); ++j) {
      CHECK(x.twist[j].inertia == y.twist[j].inertia);
      CHECK(same(x.twist[j].gain, y.twist[j].gain));
    }
    REQUIRE(x.curve.has_value() == y.curve.has_value());
    if (x.curve) {
      CHECK(x.curve->twist_rad == y.curve->twist_rad);
      CHECK(x.curve->torque_N_m == y.curve->torque_N_m);
      CHECK(x.curve->damping_N_m_s_per_rad == y.curve->damping_N_m_s_per_rad);
    }
  }
  const auto &ca = a.excitation.channels(), &cb = b.excitation.channels();
  REQUIRE(ca.size() == cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    CHECK(ca[i].inertia == cb[i].inertia);
    REQUIRE(ca[i].points.size() == cb[i].points.size());
    for (std::size_t k = 0; k < ca[i].points.size(); ++k) {
      CHECK(same(ca[i].points[k].t_s, cb[i].points[k].t_s));
      CHECK(same(ca[i].points[k].torque_N_m, cb[i].points[k].torque_N_m));
    }
  }
  CHECK(a.ramp.has_value() == b.ramp.has_value());
  if (a.ramp && b.ramp) {
    CHECK(same(a.ramp->Tm_N_m, b.ramp->Tm_N_m));
    CHECK(same(a.ramp->dTm_N_m, b.ramp->dTm_N_m));
    CHECK(same(a.ramp->ta_s, b.ramp->ta_s));
    CHECK(same(a.ramp->tb_s, b.ramp->tb_s));
    CHECK(a.ramp->inertia == b.ramp->inertia);
  }
  CHECK(a.static_initial == b.static_initial);
  if (!a.static_initial) {
    REQUIRE(a.theta0_rad.size() == b.theta0_rad.size());
    for (Eigen::Index i = 0; i < a.theta0_rad.size(); ++i) {
      CHECK(same(a.theta0_rad(i), b.theta0_rad(i)));
      CHECK(same(a.omega0_rad_s(i), b.omega0_rad_s(i)));
    }
  }
  CHECK(same(a.t_begin_s, b.t_begin_s));
  CHECK(same(a.t_end_s, b.t_end_s));
  CHECK(a.metrics.element == b.metrics.element);
  CHECK(a.metrics.body == b.metrics.body);
  CHECK(same(a.metrics.tw1_s, b.metrics.tw1_s));
  CHECK(same(a.metrics.tw2_s, b.metrics.tw2_s));
  CHECK(same(a.metrics.min_depth_fraction, b.metrics.min_depth_fraction));
  REQUIRE(a.map_Tm_N_m.size() == b.map_Tm_N_m.size());
  for (std::size_t j = 0; j < a.map_Tm_N_m.size(); ++j) CHECK(same(a.map_Tm_N_m[j], b.map_Tm_N_m[j]));
  REQUIRE(a.map_ratios.size() == b.map_ratios.size());
  for (std::size_t j = 0; j < a.map_ratios.size(); ++j) CHECK(same(a.map_ratios[j], b.map_ratios[j]));
}

void check_round_trip(const Scene& sc) {
  const std::string text = scene_to_toml(sc);
  CAPTURE(text);
  const Scene back = parse_scene(text, "<round trip>");
  check_same_scene(sc, back);
  CHECK(scene_to_toml(back) == text);  // the writer is a fixed point
}

}  // namespace

TEST_CASE("scene_to_toml parses back to the same scene: embedded, doc/scenes, fuzz seeds, stability scenes") {
  check_round_trip(paper_scene());
  check_round_trip(two_clearances_scene());
  for (const char* f : {"/doc/scenes/paper.toml", "/doc/scenes/two-clearances.toml", "/doc/scenes/driveline.toml",
                        "/fuzz/corpus/scene/geared-curve.toml", "/fuzz/corpus/scene/chatter-k5-to-J2.toml",
                        "/fuzz/corpus/scene/free-free.toml", "/fuzz/corpus/scene/stall-two-clearances.toml",
                        "/fuzz/corpus/scene/two-inertias-table.toml"}) {
    CAPTURE(f);
    check_round_trip(load_scene(std::string(CLUNK_SOURCE_DIR) + f));
  }
  for (const StabilityScene& s : stability_scenes()) {
    CAPTURE(s.name);
    check_round_trip(s.scene);
  }
}

TEST_CASE("scene_to_toml: strings with quotes, backslashes, control and non-ASCII characters; a [map]; given state") {
  const Scene sc = parse_scene(
      "name = \"a \\\"quoted\\\" \\\\ name and \\u00e9\"\nreference = \"Crowther & Singh\\twith tab\\nand a line \\\\ break\"\n"
      "[[inertia]]\nname = \"A\"\nJ = 1e-3\n[[inertia]]\nname = \"B_2\"\nJ = 1.2345678901234567e19\n"
      "[[element]]\nname = \"k\"\nfrom = \"A\"\nto = \"B_2\"\nk = 1e4\nc = 0.1\nclearance = 0.001\ndamper_in_gap = false\n"
      "[[element]]\nname = \"g\"\nfrom = \"B_2\"\nto = \"ground\"\nk = 3.3\n"
      "[[excitation]]\ntype = \"table\"\ninertia = \"A\"\nt = [0, 0.1, 0.1, 0.3]\ntorque = [1, -0.0, 2.5, 0.1]\n"
      "[[excitation]]\ntype = \"ramp\"\ninertia = \"B_2\"\nTm = 0.1\ndTm = -0.3\nta = 0.01\ntb = 0.02\n"
      "[initial]\ntype = \"given\"\ntheta = [1e-4, -2e-4]\nomega = [0.3, 0.1]\n"
      "[time]\nt_begin = -0.25\nt_end = 0.125\n[metrics]\nelement = \"k\"\nbody = \"A\"\ntw1 = 0.003\n"
      "[map]\nTm = [10, 20.5]\nratio = [0.1, 1.7]\n",
      "<strings>");
  check_round_trip(sc);
  CHECK(scene_to_toml(sc).find("torque = [1.0, -0.0, 2.5, 0.1]") != std::string::npos);
  CHECK(scene_to_toml(sc).find("J = 12345678901234567168.0") != std::string::npos);  // a float, not an int64 beyond range
}

TEST_CASE("scene_to_toml round-trips random parameter values (with_parameters, every path)") {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> factor(0.5, 2.0);
  for (const Scene& base : {paper_scene(), two_clearances_scene()}) {
    const std::vector<std::string> paths = parameter_paths(base);
    int accepted = 0;
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<ParameterAssignment> set;
      for (const std::string& p : paths)
        if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) set.emplace_back(p, get_parameter(base, p) * factor(rng));
      Scene sc;
      try {
        sc = with_parameters(base, set);
      } catch (const InputError&) {
        continue;  // refused as a file with those values would be (tb < ta, ...)
      }
      ++accepted;
      check_round_trip(sc);
    }
    CHECK(accepted >= 20);
  }
}
