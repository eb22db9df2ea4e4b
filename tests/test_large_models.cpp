// Large models: the bounded decomposition cache and the decomposition itself.
#include <dlfcn.h>
#include <doctest/doctest.h>

#include <set>
#include <string>

#include "clunk/clunk.hpp"
#include "clunk/model/lapack.hpp"
#include "clunk/model/state_space.hpp"
#include "van_loan.hpp"

using namespace clunk;
using clunk::test::van_loan;

namespace {

// The chain of benchmarks/make_chain.py: n inertias in series to ground, c of the springs with a 1 mrad
// clearance, the paper's tip-out on the first inertia.
Scene chain_scene(int n, int c, double t_end) {
  const int step = std::max(1, (n - 1) / c);
  std::set<int> gaps;
  for (int j = 0; j < c; ++j) gaps.insert(1 + step * j);
  std::string t = "name = \"chain\"\n";
  for (int i = 0; i < n; ++i) {
    t += "[[inertia]]\nname = \"J";
    t += std::to_string(i + 1);
    t += "\"\nJ = ";
    t += std::to_string(0.01 + 0.04 * (i % 5));
    t += "\n";
  }
  for (int i = 0; i < n; ++i) {
    const bool last = i == n - 1;
    t += "[[element]]\nname = \"k";
    t += std::to_string(i + 1);
    t += "\"\nfrom = \"J";
    t += std::to_string(i + 1);
    t += "\"\nto = \"";
    if (last) {
      t += "ground";
    } else {
      t += "J";
      t += std::to_string(i + 2);
    }
    t += last ? "\"\nk = 1400.0\nc = 2.95\n" : "\"\nk = 1e5\nc = 0.5\n";
    if (gaps.count(i)) t += "clearance = 0.001\n";
  }
  t += "[excitation]\ntype = \"ramp\"\ninertia = \"J1\"\nTm = 80.0\ndTm = -80.0\nta = 0.025\ntb = 0.075\n[time]\nt_end = ";
  t += std::to_string(t_end);
  t += "\n";
  return parse_scene(t, "chain.toml");
}

// The largest distance from an eigenvalue of `a` to its nearest unused one of `b` (each used once):
// two eigensolvers list the same spectrum in their own orders.
double matched_distance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  REQUIRE(a.size() == b.size());
  std::vector<bool> used(static_cast<std::size_t>(b.size()), false);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    Eigen::Index best = -1;
    double d = 1e300;
    for (Eigen::Index i = 0; i < b.size(); ++i)
      if (!used[static_cast<std::size_t>(i)] && std::abs(b(i) - a(k)) < d) {
        d = std::abs(b(i) - a(k));
        best = i;
      }
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace

TEST_CASE("a 40-inertia chain's decompositions agree with independent methods in engaged and open configurations") {
  // Eigenvalues against Eigen's EigenSolver on the whole (unprojected) state matrix, the propagation against
  // the Van Loan exponential; every clearance engaged, every one open (floating groups: rigid and slow
  // modes), and alternating.
  const Scene sc = chain_scene(40, 8, 0.1);
  const Model& m = *sc.model;
  const int n = m.n_inertias();
  const double w0 = velocity_scale(m);
  const Eigen::VectorXd Jinv = m.J().cwiseInverse();
  Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(2 * n, 0.002, -0.001);
  x0.tail(n) = Eigen::VectorXd::LinSpaced(n, 1.5, -0.7) / w0;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), slope = Eigen::VectorXd::Zero(n);
  u(0) = 60.0;
  slope(0) = -1600.0;
  for (int variant = 0; variant < 3; ++variant) {
    Configuration cfg = m.all_contact();
    int j = 0;
    for (int e : m.nonlinear_elements()) {
      if (variant == 1 || (variant == 2 && j % 2 == 0)) cfg.state[static_cast<std::size_t>(e)] = 0;
      ++j;
    }
    CAPTURE(m.describe(cfg));
    REQUIRE(2 * n >= SpectralPropagator::kStructuredFrom);
    const SpectralPropagator p(m, cfg, w0);  // automatic: structured
    const SpectralPropagator dense(m, cfg, w0, SpectralPropagator::Method::dense);
    const Eigen::MatrixXd A = state_matrix(m, cfg, w0);
    // Eigenvalues: each of the modal part is one of the full matrix's; the full matrix's others are the
    // rigid coordinates' zeros.
    const Eigen::VectorXcd full = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    const double scale = full.cwiseAbs().maxCoeff();
    std::vector<bool> used(static_cast<std::size_t>(full.size()), false);
    for (Eigen::Index k = 0; k < p.eigenvalues().size(); ++k) {
      Eigen::Index best = 0;
      double d = 1e300;
      for (Eigen::Index i = 0; i < full.size(); ++i)
        if (!used[static_cast<std::size_t>(i)] && std::abs(full(i) - p.eigenvalues()(k)) < d) {
          d = std::abs(full(i) - p.eigenvalues()(k));
          best = i;
        }
      used[static_cast<std::size_t>(best)] = true;
      CHECK(d <= 1e-9 * scale);
    }
    for (Eigen::Index i = 0; i < full.size(); ++i)
      if (!used[static_cast<std::size_t>(i)]) CHECK(std::abs(full(i)) <= 1e-7 * scale);
    CHECK(p.eigenvalues().size() == 2 * n - p.n_rigid() - p.n_free());
    // The dense method (complex LU of T, dense products, Eigen's EigenSolver) gives the same eigenvalues
    // (in its own order: the structured method's are LAPACK's), to rounding.
    CHECK(p.used_lapack() == lapack::available());
    CHECK(!dense.used_lapack());
    CHECK(matched_distance(dense.eigenvalues(), p.eigenvalues()) <= 1e-11 * scale);
    CHECK(dense.condition() == doctest::Approx(p.condition()).epsilon(1e-6));
    // Propagation.
    ModalCoeffs k{p.project_state(x0), p.project_accel(Jinv.cwiseProduct(u + m.offsets(cfg))),
                  p.project_accel(Jinv.cwiseProduct(slope))};
    Eigen::VectorXd b0 = Eigen::VectorXd::Zero(2 * n), b1 = Eigen::VectorXd::Zero(2 * n);
    b0.tail(n) = Jinv.cwiseProduct(u + m.offsets(cfg)) / w0;
    b1.tail(n) = Jinv.cwiseProduct(slope) / w0;
    for (double tau : {0.0, 1e-5, 3e-4, 4e-3}) {
      CAPTURE(tau);
      Eigen::VectorXcd c, cdot;
      p.evaluate(k, tau, c, cdot);
      const Eigen::VectorXd x = p.reconstruct(c);
      const Eigen::VectorXd ref = van_loan(A, b0, b1, x0, tau);
      CHECK((x - ref).norm() <= 1e-10 * (ref.norm() + x0.norm()));
      ModalCoeffs kd{dense.project_state(x0), dense.project_accel(Jinv.cwiseProduct(u + m.offsets(cfg))),
                     dense.project_accel(Jinv.cwiseProduct(slope))};
      dense.evaluate(kd, tau, c, cdot);
      CHECK((dense.reconstruct(c) - x).norm() <= 1e-12 * (ref.norm() + x0.norm()));
    }
  }
}

TEST_CASE("results do not depend on the decomposition cache's bound, and its counters follow from the events") {
  const Scene sc = chain_scene(10, 5, 0.25);
  const Model& m = *sc.model;
  const std::size_t each = SpectralPropagator::memory_bytes(m);
  const Solution ref = simulate(sc);  // default bound: nothing evicted
  const std::vector<Event>& ev = ref.events();
  REQUIRE(ev.size() > 50);
  // The run's configurations, replayed from its events onto the initial one. Every event here is at its own
  // instant (none fires at a segment start), so each segment start looks up one configuration: the one
  // its predecessor ended in, changed by the event between them, if any.
  for (std::size_t i = 1; i < ev.size(); ++i) REQUIRE(ev[i].t_s > ev[i - 1].t_s);
  Configuration cfg = sc.initial_state().config.value();
  std::set<std::uint64_t> distinct{m.key(cfg)};
  for (const Event& e : ev) {
    REQUIRE(!e.friction);
    cfg.state[static_cast<std::size_t>(e.element)] = e.to;
    distinct.insert(m.key(cfg));
  }
  const std::size_t segments = ref.segments().size();
  REQUIRE(distinct.size() > 10);
  CHECK(ref.summary().configurations == distinct.size());
  CHECK(ref.summary().cache_hits == segments - distinct.size());
  CHECK(ref.summary().cache_evictions == 0);
  CHECK(ref.summary().peak_decomposition_bytes == distinct.size() * each);
  CHECK(ref.summary().solution_decomposition_bytes == distinct.size() * each);

  const auto same = [&](const Solution& s) {
    REQUIRE(s.events().size() == ev.size());
    for (std::size_t i = 0; i < ev.size(); ++i) {
      CHECK(s.events()[i].t_s == ev[i].t_s);  // bit for bit
      CHECK(s.events()[i].element == ev[i].element);
      CHECK(s.events()[i].to == ev[i].to);
    }
    REQUIRE(s.segments().size() == segments);
    for (std::size_t i = 0; i < segments; ++i) {
      CHECK(s.segments()[i].t_end_s == ref.segments()[i].t_end_s);
      CHECK(s.segments()[i].coeffs.c0 == ref.segments()[i].coeffs.c0);
      CHECK(s.segments()[i].coeffs.b0 == ref.segments()[i].coeffs.b0);
      CHECK(s.segments()[i].coeffs.b1 == ref.segments()[i].coeffs.b1);
      CHECK(s.segments()[i].u0_N_m == ref.segments()[i].u0_N_m);
      CHECK(s.segments()[i].u1_N_m_s == ref.segments()[i].u1_N_m_s);
    }
    const State a = s.state(s.t_end()), b = ref.state(ref.t_end());
    CHECK(a.theta_rad == b.theta_rad);
    CHECK(a.omega_rad_s == b.omega_rad_s);
  };

  // A bound of exactly one decomposition: every configuration change evicts the one resident entry. The
  // Solution being built holds every decomposition it used, so an evicted one comes back from there (a
  // hit): the decompositions are the distinct configurations, as before.
  SimulationOverrides one;
  one.max_decomposition_bytes = each;
  Workspace ws(m);
  {
    const Solution s = simulate(sc, one, &ws);
    same(s);
    CHECK(s.summary().configurations == distinct.size());
    CHECK(s.summary().cache_hits == segments - distinct.size());
    CHECK(s.summary().cache_evictions == ev.size());
    CHECK(s.summary().peak_decomposition_bytes == each);
    CHECK(s.summary().decomposition_bytes == each);
    CHECK(s.summary().solution_decomposition_bytes == distinct.size() * each);
  }
  // Again on the same workspace, the first Solution gone: the one cached entry is the last configuration
  // of the first run; nothing else survives, so every other configuration is decomposed anew, and the
  // numbers are bit for bit those of the first decompositions.
  Configuration last = sc.initial_state().config.value();
  for (const Event& e : ev) last.state[static_cast<std::size_t>(e.element)] = e.to;
  REQUIRE(m.key(last) != m.key(sc.initial_state().config.value()));
  {
    Solution s = simulate(sc, one, &ws);
    same(s);
    // The initial lookup evicts the last configuration, and no Solution holds it: it is decomposed again.
    CHECK(s.summary().configurations == distinct.size());
    CHECK(s.summary().cache_evictions == ev.size() + 1);
    // Its segments' storage goes back to the workspace, which lets their decompositions go at once.
    ws.recycle(std::move(s));
    CHECK(s.segments().empty());
  }
  // Once more, filling the recycled segments: bit for bit the same, and the counters are those of the run
  // before (no recycled segment kept a decomposition alive).
  {
    const Solution s = simulate(sc, one, &ws);
    same(s);
    CHECK(s.summary().configurations == distinct.size());
    CHECK(s.summary().cache_hits == segments - distinct.size());
    CHECK(s.summary().cache_evictions == ev.size() + 1);
  }
  // A bound of three: fewer evictions than with one, the same results.
  SimulationOverrides three;
  three.max_decomposition_bytes = 3 * each;
  const Solution s3 = simulate(sc, three);
  same(s3);
  CHECK(s3.summary().cache_evictions > 0);
  CHECK(s3.summary().cache_evictions < ev.size());
  CHECK(s3.summary().peak_decomposition_bytes == 3 * each);
}

TEST_CASE("a configuration decomposed twice gives bit-identical numbers") {
  const Scene sc = chain_scene(30, 6, 0.1);
  const Model& m = *sc.model;
  const Configuration cfg = sc.initial_state().config.value();
  const double w0 = velocity_scale(m);
  for (const auto method : {SpectralPropagator::Method::dense, SpectralPropagator::Method::structured}) {
    const SpectralPropagator a(m, cfg, w0, method), b(m, cfg, w0, method);
    CHECK(a.eigenvalues() == b.eigenvalues());
    CHECK(a.condition() == b.condition());
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(2 * m.n_inertias(), -1.0, 1.0);
    CHECK(a.project_state(x) == b.project_state(x));
    Eigen::RowVectorXd g = Eigen::RowVectorXd::LinSpaced(2 * m.n_inertias(), 0.5, 2.0);
    CHECK(a.functional(g) == b.functional(g));
  }
}

namespace {
// The 40-inertia chain with 8 clearances that the dgeev tests decompose (2n = 80: dgeev by default).
struct DgeevChain {
  DgeevChain() { REQUIRE(lapack::available()); }  // OpenBLAS: scripts/install-deps.sh installs it
  const Scene sc = chain_scene(40, 8, 0.3);
  const Model& m = *sc.model;
  const int n = m.n_inertias();
  const double w0 = velocity_scale(m);
};
using E = SpectralPropagator::Eigensolver;
constexpr auto structured = SpectralPropagator::Method::structured;
}  // namespace

TEST_CASE_FIXTURE(DgeevChain, "OpenBLAS runs each decomposition on one thread, also after a program raised its thread count") {
  const Configuration cfg = m.all_contact();
  const SpectralPropagator a(m, cfg, w0, structured, E::lapack);
  REQUIRE(a.used_lapack());
  // The library clunk loaded, as another user of it in the process (numpy) sees it.
  void* handle = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_NOLOAD);
  REQUIRE(handle != nullptr);
  const auto get = reinterpret_cast<int (*)()>(dlsym(handle, "openblas_get_num_threads"));
  const auto set = reinterpret_cast<void (*)(int)>(dlsym(handle, "openblas_set_num_threads"));
  REQUIRE((get != nullptr && set != nullptr));
  CHECK(get() == 1);
  set(2);
  REQUIRE(get() == 2);  // OpenBLAS takes any count up to its build's 64, on any number of cores
  const SpectralPropagator b(m, cfg, w0, structured, E::lapack);
  CHECK(get() == 1);
  CHECK(b.eigenvalues() == a.eigenvalues());
  CHECK(b.condition() == a.condition());
  dlclose(handle);
}

TEST_CASE_FIXTURE(DgeevChain, "LAPACK's dgeev and Eigen's EigenSolver decompose a large model alike, and its events agree") {
  Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(2 * n, 0.002, -0.001);
  x0.tail(n) = Eigen::VectorXd::LinSpaced(n, 1.5, -0.7) / w0;
  for (int variant = 0; variant < 2; ++variant) {
    Configuration cfg = m.all_contact();
    if (variant == 1)
      for (int e : m.nonlinear_elements()) cfg.state[static_cast<std::size_t>(e)] = 0;
    CAPTURE(m.describe(cfg));
    const SpectralPropagator a(m, cfg, w0, structured, E::lapack), b(m, cfg, w0, structured, E::eigen);
    CHECK(a.used_lapack());
    CHECK(!b.used_lapack());
    const double scale = a.eigenvalues().cwiseAbs().maxCoeff();
    CHECK(matched_distance(a.eigenvalues(), b.eigenvalues()) <= 1e-11 * scale);
    CHECK(a.condition() == doctest::Approx(b.condition()).epsilon(1e-6));
    // Free motion from x0: the same states (the bound of the dense-against-structured check above).
    const ModalCoeffs ka{a.project_state(x0), a.project_accel(Eigen::VectorXd::Zero(n)),
                         a.project_accel(Eigen::VectorXd::Zero(n))};
    const ModalCoeffs kb{b.project_state(x0), b.project_accel(Eigen::VectorXd::Zero(n)),
                         b.project_accel(Eigen::VectorXd::Zero(n))};
    for (double tau : {0.0, 2e-4, 3e-3}) {
      Eigen::VectorXcd ca, cb, d;
      a.evaluate(ka, tau, ca, d);
      b.evaluate(kb, tau, cb, d);
      CHECK((a.reconstruct(ca) - b.reconstruct(cb)).norm() <= 1e-12 * x0.norm());
    }
  }
  // The whole run: the same event sequence, and the times as close as the problem defines them. Its impacts
  // amplify rounding: moving Tm by one ulp (80 to 80 + 1.4e-14 N m) moves this run's late event times by up
  // to 1.4e-10 s (measured with clunk simulate), its first ten by at most 5e-14 s. The two eigensolvers'
  // roundings differ by a few such steps: up to 4e-12 s in the first ten events, 4e-10 s in all.
  Workspace wl(m, E::lapack), we(m, E::eigen);
  const Solution sl = simulate(sc, {}, &wl), se = simulate(sc, {}, &we);
  REQUIRE(sl.events().size() > 50);
  REQUIRE(sl.events().size() == se.events().size());
  double first = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < sl.events().size(); ++i) {
    CHECK(sl.events()[i].element == se.events()[i].element);
    CHECK(sl.events()[i].to == se.events()[i].to);
    const double d = std::abs(sl.events()[i].t_s - se.events()[i].t_s);
    worst = std::max(worst, d);
    if (i < 10) first = std::max(first, d);
  }
  MESSAGE("event-time differences, dgeev against EigenSolver: " << first << " s (first ten), " << worst << " s (all)");
  CHECK(first <= 1e-11);
  CHECK(worst <= 1e-9);
  // automatic picks dgeev for this model (2n = 80): the lapack run, bit for bit.
  const Solution s = simulate(sc);
  REQUIRE(s.events().size() == sl.events().size());
  for (std::size_t i = 0; i < s.events().size(); ++i) CHECK(s.events()[i].t_s == sl.events()[i].t_s);
}
