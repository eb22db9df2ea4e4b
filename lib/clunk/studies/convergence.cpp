#include "clunk/studies/convergence.hpp"
#include "clunk/analysis.hpp"

#include <algorithm>
#include <limits>

#include "clunk/errors.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/simulation.hpp"

namespace clunk {
namespace {

ConvergenceRow bdf_row(const Scene& sc, int element, int body, const BdfOptions& b) {
  const BdfSolution s = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, b);
  // First primary impact: the first gap exit on the side opposite to the one the gap was entered from.
  double td = -1.0;
  std::int8_t entered = 0;
  for (const Event& e : s.events()) {
    if (e.element != element || e.friction) continue;
    if (e.to == 0) entered = e.from;
    else if (entered != 0 && e.to != entered) {
      td = e.t_s;
      break;
    }
  }
  if (td < 0.0) throw NumericalError("the BDF run has no primary impact");
  double peak = std::numeric_limits<double>::infinity();
  const int n = sc.model->n_inertias();
  for (std::size_t i = 0; i < s.times().size(); ++i)
    if (s.times()[i] > td && s.times()[i] <= td + 5e-4) peak = std::min(peak, s.rates()[i](n + body));
  ConvergenceRow r;
  r.rtol = b.rtol;
  r.atol = b.atol_value();
  r.hmax_s = b.hmax_s;
  r.peak_rad_s2 = peak;
  r.steps = s.statistics().steps;
  r.wall_time_s = s.summary().wall_time_s;
  return r;
}

void finish(ConvergenceStudy& st, double exact) {
  const double last = st.rows.back().peak_rad_s2;
  for (ConvergenceRow& r : st.rows) {
    r.gamma_percent = 100.0 * (r.peak_rad_s2 / last - 1.0);
    r.true_error_percent = 100.0 * (r.peak_rad_s2 / exact - 1.0);
  }
}

}  // namespace

ConvergenceResult run_convergence(const Scene& base, double Tm, double dTm) {
  const Scene sc = base.with_ramp(Tm, dTm);
  const int element = metric_element(sc);
  const int body = metric_body(sc, element);
  ConvergenceResult out;
  out.Tm_N_m = Tm;
  out.dTm_N_m = dTm;

  const Solution ex = simulate(sc);
  ImpactOptions io;
  io.element = element;
  const ImpactAnalysis a = analyse_impacts(ex, io);
  if (!a.d) throw NumericalError("the exact run has no primary impact");
  out.exact_t_d_s = a.impacts[*a.d].t_s;
  const auto tm = first_extremum(ex, Quantity{Quantity::Kind::alpha, body}, out.exact_t_d_s, out.exact_t_d_s + 5e-4, -1);
  if (!tm) throw NumericalError("no minimum of the body's acceleration after the first primary impact");
  out.exact_peak_time_s = *tm;
  out.exact_peak_rad_s2 = ex.state(*tm).alpha_rad_s2(body);

  out.study1.name = "Study I: rtol varied, atol = rtol/1000, hmax = 4e-5 s";
  for (double rtol : {1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5}) {
    BdfOptions b;
    b.rtol = rtol;
    b.hmax_s = 4e-5;
    out.study1.rows.push_back(bdf_row(sc, element, body, b));
  }
  out.study2.name = "Study II: hmax varied, rtol = 1e-3, atol = 1e-6";
  for (double hmax : {1.6e-4, 8e-5, 4e-5, 2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6}) {
    BdfOptions b;
    b.rtol = 1e-3;
    b.hmax_s = hmax;
    out.study2.rows.push_back(bdf_row(sc, element, body, b));
  }
  finish(out.study1, out.exact_peak_rad_s2);
  finish(out.study2, out.exact_peak_rad_s2);
  return out;
}

}  // namespace clunk
