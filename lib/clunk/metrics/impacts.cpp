#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impacts_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "clunk/errors.hpp"
#include "clunk/metrics/signals_internal.hpp"
#include "clunk/solver/event_locator.hpp"

namespace clunk {

std::string to_string(ImpactKind k) {
  switch (k) {
    case ImpactKind::primary: return "primary";
    case ImpactKind::secondary: return "secondary";
    case ImpactKind::single_sided: return "single-sided";
  }
  return "";
}

const Impact* ImpactAnalysis::at(const std::string& label) const {
  for (const Impact& i : impacts)
    if (i.label == label) return &i;
  return nullptr;
}

std::string q1_class(int primaries, int single_sided) {
  const int D = primaries / 2;
  const int S = primaries % 2 + single_sided;
  if (D == 0) return S == 0 ? "0" : S == 1 ? "S(1)" : "S(m)";
  return D == 1 && S == 0 ? "D(1)" : "D(m)";
}

namespace {

// Period of the lowest oscillatory mode of the contact configuration that ends at t (left limit).
double lowest_period(const Solution& sol, double t) {
  const SpectralPropagator& p = *sol.segments()[sol.segment_index_left(t)].propagator;
  const double rate = p.oscillatory_rate(1);
  return rate > 0.0 ? 2.0 * std::numbers::pi / rate : std::numeric_limits<double>::infinity();
}

// Deepest excursion of s*psi below the boundary s*delta/2 during the visit [t0, t1] that `exit` ends, as a
// fraction of delta: the certified minimum of s*psi, within 1e-12 delta. The solver's scan measured it when
// asked (SimulationOptions::visit_depth_element); else it is searched here, over the same visit.
double visit_depth(const Solution& sol, const Event& exit, std::int8_t s, double t0, double t1, EventLocator& loc) {
  const int e = exit.element;
  const double delta = sol.model().element(e).clearance_rad;
  const double extreme = std::isfinite(exit.visit_extreme_rad)
                             ? exit.visit_extreme_rad
                             : certified_minimum(sol, {Quantity::Kind::twist, e}, s, t0, t1, 1e-12 * delta, loc);
  return std::clamp((0.5 * delta - extreme) / delta, 0.0, 1.0);
}

}  // namespace

ImpactAnalysis analyse_impacts(const Solution& sol, const ImpactOptions& opt) {
  EventLocator loc;
  return analyse_impacts(sol, opt, loc);
}

ImpactAnalysis analyse_impacts(const Solution& sol, const ImpactOptions& opt, EventLocator& loc) {
  const Model& m = sol.model();
  if (opt.element < 0 || opt.element >= m.n_elements() || !m.element(opt.element).has_clearance())
    throw InputError("metrics", "element", "must name a clearance element");
  ImpactAnalysis out;
  std::optional<double> entry_t;
  std::optional<double> last_impact;
  std::int8_t entry_from = 0;
  bool entry_slow = false;
  // A run that starts in the gap: the first exit is treated as crossing from the centre (primary).
  if (sol.segments().front().propagator->config().state[static_cast<std::size_t>(opt.element)] == 0) {
    entry_t = sol.t_begin();
    entry_from = 0;
    entry_slow = true;
  }
  for (const Event& ev : sol.events()) {
    if (ev.element != opt.element || ev.friction) continue;
    if (ev.to == 0) {
      entry_t = ev.t_s;
      entry_from = ev.from;
      // A rebound re-opens the gap within rebound_fraction of the lowest contact period after an impact.
      entry_slow = !last_impact || ev.t_s - *last_impact >= opt.rebound_fraction * lowest_period(sol, ev.t_s);
      continue;
    }
    if (!entry_t) continue;  // a contact-to-contact change cannot happen; guard anyway
    Impact im;
    im.t_s = ev.t_s;
    im.t_entry_s = *entry_t;
    im.side = ev.to;
    im.entered_from = entry_from;
    im.slow_driven = entry_slow;
    if (entry_from != ev.to) {
      im.kind = ImpactKind::primary;
      im.depth_fraction = 1.0;
    } else {
      im.kind = entry_slow ? ImpactKind::single_sided : ImpactKind::secondary;
      im.depth_fraction = visit_depth(sol, ev, ev.to, *entry_t, ev.t_s, loc);
    }
    out.impacts.push_back(im);
    last_impact = ev.t_s;
    entry_t.reset();
  }
  // Counts and labels.
  int primaries_seen = 0;
  for (std::size_t i = 0; i < out.impacts.size(); ++i) {
    Impact& im = out.impacts[i];
    if (im.kind == ImpactKind::primary) {
      ++out.primaries;
      ++primaries_seen;
      if (primaries_seen == 1) {
        out.d = i;
        im.label = std::string(1, 'd');
        out.t_c_s = im.t_entry_s;
      } else if (primaries_seen == 2) {
        out.g = i;
        im.label = std::string(1, 'g');
        out.t_f_s = im.t_entry_s;
      }
    } else if (im.kind == ImpactKind::secondary) {
      ++out.secondaries;
      const bool significant = im.depth_fraction >= opt.min_depth_fraction;
      if (significant && primaries_seen == 1 && !out.e) {
        out.e = i;
        im.label = std::string(1, 'e');
      } else if (significant && primaries_seen == 2 && !out.h) {
        out.h = i;
        im.label = std::string(1, 'h');
      }
    } else {
      ++out.single_sided;
    }
  }
  // c is the first gap entry of the run even if it did not lead to d.
  for (const Event& ev : sol.events())
    if (ev.element == opt.element && !ev.friction && ev.to == 0) {
      out.t_c_s = ev.t_s;
      break;
    }
  out.Q1 = q1_class(out.primaries, out.single_sided);
  return out;
}

}  // namespace clunk
