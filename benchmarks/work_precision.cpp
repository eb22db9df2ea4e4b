// Work-precision: CPU time against error, exact solver and BDF (both event modes, a sweep of rtol and hmax),
// measured in one run on the same work: the case M(5,9) and the 45-case map M of eq 8. Errors are against the
// exact solution: first primary impact time, the theta_ddot_3 peak after it (as clunk converge reads it), and
// the whole event sequence (missing, spurious, worst time error).
// Usage: clunk_work_precision [--quick] OUT_DIR   (writes OUT_DIR/work_precision.csv; render with
//        cd OUT_DIR && gnuplot work_precision.gp)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/solver/simulate.hpp"

using namespace clunk;

namespace {

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Best of `reps` CPU times of f.
double timed(const std::function<void()>& f, int reps) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < reps; ++r) {
    const double t0 = cpu_seconds();
    f();
    best = std::min(best, cpu_seconds() - t0);
  }
  return best;
}

struct Reference {
  std::vector<Event> events;
  double t_d = 0.0, peak = 0.0;
};

std::optional<double> first_primary(const std::vector<Event>& ev, int element) {
  std::int8_t entered = 0;
  for (const Event& e : ev) {
    if (e.element != element) continue;
    if (e.to == 0) entered = e.from;
    else if (entered != 0 && e.to != entered) return e.t_s;
  }
  return std::nullopt;
}

Reference reference(const Scene& sc) {
  SimulationOptions o;
  o.t_end_s = sc.t_end_s;
  const Solution s = simulate(sc.model, sc.excitation, sc.initial_state(), o);
  Reference r;
  r.events = s.events();
  r.t_d = *first_primary(r.events, 1);
  const auto tm = first_extremum(s, Quantity{Quantity::Kind::alpha, 2}, r.t_d, r.t_d + 5e-4, -1);
  r.peak = s.state(*tm).alpha_rad_s2(2);
  return r;
}

struct Row {
  std::string work, method;
  double rtol = 0, hmax = 0, cpu_s = 0;
  double td_err = 0, peak_err = 0, worst_event_err = 0;
  std::size_t missing = 0, spurious = 0, events = 0;
};

void write_csv(std::FILE* f, const Row& r) {
  std::fprintf(f, "%s,%s,%g,%g,%.6e,%.6e,%.6e,%.6e,%zu,%zu,%zu\n", r.work.c_str(), r.method.c_str(), r.rtol, r.hmax,
               r.cpu_s, r.td_err, r.peak_err, r.worst_event_err, r.missing, r.spurious, r.events);
}

// Console progress now; the CSV at the end, grouped by (work, method, hmax) so that each curve is contiguous.
void report(std::vector<Row>& rows, const Row& r) {
  rows.push_back(r);
  std::printf("%-5s %-14s rtol %-8g hmax %-8g cpu %9.3f ms  td err %.2e  peak err %.2e  events %zu (-%zu +%zu, worst %.2e)\n",
              r.work.c_str(), r.method.c_str(), r.rtol, r.hmax, 1e3 * r.cpu_s, r.td_err, r.peak_err, r.events, r.missing,
              r.spurious, r.worst_event_err);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    else out = argv[i];
  }
  if (out.empty()) {
    std::fprintf(stderr, "usage: clunk_work_precision [--quick] OUT_DIR\n");
    return 2;
  }
  std::FILE* f = std::fopen((out + "/work_precision.csv").c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "cannot write %s/work_precision.csv\n", out.c_str());
    return 2;
  }
  std::fprintf(f, "work,method,rtol,hmax_s,cpu_s,td_error_s,peak_rel_error,worst_event_error_s,missing,spurious,events\n");
  std::vector<Row> rows;

  const Scene base = paper_scene();
  const MapGrid grid = paper_map_grid();
  std::vector<Scene> cases;
  for (double Tm : grid.Tm_N_m)
    for (double r : grid.ratios) cases.push_back(base.with_ramp(Tm, -r * Tm));
  const Scene m59 = base.with_ramp(120.0, -168.0);
  std::vector<Reference> refs;
  for (const Scene& sc : cases) refs.push_back(reference(sc));
  const Reference ref59 = reference(m59);

  // Exact solver.
  {
    SimulationOptions o;
    o.t_end_s = 0.5;
    Row r{"M59", "exact"};
    r.cpu_s = timed([&] { (void)simulate(m59.model, m59.excitation, m59.initial_state(), o); }, 20);
    r.td_err = 1e-13;  // its event tolerance: the exact solver is the reference (closed-form tests: 1e-12 s)
    r.peak_err = 1e-13;
    r.worst_event_err = 1e-13;
    r.events = ref59.events.size();
    report(rows, r);
    Row m{"map", "exact"};
    m.cpu_s = timed([&] {
      Workspace ws(*base.model);
      for (const Scene& sc : cases) (void)simulate(sc.model, sc.excitation, sc.initial_state(), o, &ws);
    }, 5);
    m.td_err = m.peak_err = m.worst_event_err = 1e-13;
    for (const Reference& rf : refs) m.events += rf.events.size();
    report(rows, m);
  }

  const std::vector<double> rtols = quick ? std::vector<double>{1e-2, 1e-3, 1e-5} : std::vector<double>{1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  const std::vector<double> hmaxs = quick ? std::vector<double>{4e-5} : std::vector<double>{1e-3, 4e-5, 1e-5};
  for (BdfEvents mode : {BdfEvents::step_over, BdfEvents::located}) {
    const std::string name = mode == BdfEvents::step_over ? "bdf-step-over" : "bdf-located";
    for (double hmax : hmaxs)
      for (double rtol : rtols) {
        BdfOptions b;
        b.rtol = rtol;
        b.hmax_s = hmax;
        b.events = mode;
        const auto measure = [&](const Scene& sc, const Reference& rf, Row& r, double& cpu) {
          std::optional<BdfSolution> s;
          cpu += timed([&] { s.emplace(simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.5, b)); }, 1);
          const EventComparison c = compare_events(rf.events, s->events());
          r.missing += c.missing;
          r.spurious += c.spurious;
          r.events += c.other;
          r.worst_event_err = std::max(r.worst_event_err, c.max_time_error_s);
          const auto td = first_primary(s->events(), 1);
          double peak = std::numeric_limits<double>::infinity();
          if (td) {
            r.td_err = std::max(r.td_err, std::abs(*td - rf.t_d));
            const int n = sc.model->n_inertias();
            for (std::size_t i = 0; i < s->times().size(); ++i)
              if (s->times()[i] > *td && s->times()[i] <= *td + 5e-4) peak = std::min(peak, s->rates()[i](n + 2));
            r.peak_err = std::max(r.peak_err, std::abs(peak / rf.peak - 1.0));
          } else {
            r.td_err = r.peak_err = 1.0;
          }
        };
        Row r{"M59", name, rtol, hmax};
        double cpu = 0.0;
        measure(m59, ref59, r, cpu);
        r.cpu_s = cpu;
        report(rows, r);
        if (hmax == 1e-5 && rtol < 1e-8) continue;  // the map at these settings takes minutes; M59 shows the trend
        Row m{"map", name, rtol, hmax};
        double mcpu = 0.0;
        for (std::size_t i = 0; i < cases.size(); ++i) measure(cases[i], refs[i], m, mcpu);
        m.cpu_s = mcpu;
        report(rows, m);
      }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.work, a.method, a.hmax) < std::tie(b.work, b.method, b.hmax);
  });
  for (const Row& r : rows) write_csv(f, r);
  std::fclose(f);
  return 0;
}
