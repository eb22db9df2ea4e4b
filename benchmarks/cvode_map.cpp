// clunk_cvode_map: an independent speed reference for the paper's 45-case excitation map (eq 8): SUNDIALS
// CVODE (BDF, rootfinding) on each case, checked against clunk's exact solver.
// Usage: clunk_cvode_map [RTOL]   (default 1e-9)
//
// What CVODE integrates. Eq 1 as the first-order system x = [theta; theta_dot] (rad, rad/s) in the current
// contact configuration: theta_ddot = J^-1 (u(t) + f - K theta - C theta_dot), with K, C and the offsets f of
// that configuration from clunk::Model (stiffness, damping, offsets) and u the affine piece of the ramp that
// holds on the current excitation interval (Excitation::affine_on_piece, as the exact solver takes it). This
// mirrors BdfEvents::located of lib/clunk/solver/bdf.cpp with CVODE in place of GSL's msbdf:
//  - the right-hand side is smooth between events (the contact state is not re-read from theta);
//  - the root functions are the exact solver's witnesses of the current piece of every nonlinear element
//    (Model::witnesses: w = sigma psi + kappa >= 0 while the piece holds), with root direction -1, so only a
//    witness going negative is a root; an element in contact has one witness, the other slot is constant 1;
//  - at a root the element enters the witness's piece, and CVODE restarts from the located state (CVodeReInit);
//  - the ramp's corners ta and tb are stop times (CVodeSetStopTime): there the excitation piece changes and
//    CVODE restarts as well, as the located BDF restarts its history at a breakpoint.
// The paper scene has no friction, so friction (bdf.cpp's stick/slip logic) is left out; a scene with a
// friction element is refused.
//
// CVODE settings: BDF (CVodeCreate(CV_BDF)), Newton with the dense direct solver and the analytic Jacobian
// [[0, I], [-J^-1 K, -J^-1 C]] (constant within a configuration); scalar tolerances rtol and atol = rtol * 1e-3,
// the paper's (MATLAB AbsTol = RelTol / 1000) and clunk's BdfOptions default. With angles of 0.01-0.2 rad the
// relative part dominates for theta; atol only matters for components near zero. No maximum step: the
// discontinuities are roots or stop times, so none is needed. The step limit per CVode call is raised so a
// long interval is not cut off. One CVODE instance serves every case: CVodeReInit, never a new CVodeInit.
//
// What is measured. CPU time (clock_gettime CLOCK_PROCESS_CPUTIME_ID) of the CVODE integrations of all 45 cases,
// best of 3 repetitions. Scenes and static initial states are built beforehand, outside the timer; CVODE stores
// no trajectory, only the events (clunk's Solution keeps the whole motion). Steps and right-hand-side
// evaluations are CVODE's counters summed over all restarts of one repetition. The reference is clunk::simulate
// on the same scene with the scene's options, as clunk::run_map runs each case; a case reproduces it when the
// sequences of (element, from, to) are equal, and the event-time error is the largest |t_cvode - t_exact| over
// the cases that reproduce it.
//
// Output: stdout, one CSV line
//   rtol,atol,cases,cases_with_exact_sequence,max_event_time_error_s,cvode_cpu_s,cvode_steps,cvode_rhs_evals
// stderr: the cases that differ and a summary. Exit 2 for a bad argument or scene, 3 if a SUNDIALS call fails.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/simulation.hpp"

namespace {

using clunk::Event;

// SUNDIALS flags: negative on failure; CV_SUCCESS = 0, CV_TSTOP_RETURN and CV_ROOT_RETURN > 0.
int check(int flag, const char* call) {
  if (flag < 0) {
    std::fprintf(stderr, "clunk_cvode_map: %s failed: flag %d (%s)\n", call, flag, CVodeGetReturnFlagName(flag));
    std::exit(3);
  }
  return flag;
}
// The linear-solver interface (CVodeSetLinearSolver, CVodeSetJacFn) has its own flag names.
void check_ls(int flag, const char* call) {
  if (flag != CVLS_SUCCESS) {
    std::fprintf(stderr, "clunk_cvode_map: %s failed: flag %d (%s)\n", call, flag, CVodeGetLinReturnFlagName(flag));
    std::exit(3);
  }
}
template <class T>
T check_ptr(T p, const char* call) {
  if (!p) {
    std::fprintf(stderr, "clunk_cvode_map: %s returned NULL\n", call);
    std::exit(3);
  }
  return p;
}

double cpu_time_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Eq 1 in one contact configuration on one affine piece of the excitation: all the CVODE callbacks read.
class PiecewiseSystem {
 public:
  explicit PiecewiseSystem(const clunk::Model& model)
      : model_(&model), n_(model.n_inertias()), inv_J_per_kg_m2_(model.J().cwiseInverse()),
        A_(n_, 2 * n_), accel0_rad_s2_(n_), accel1_rad_s3_(n_) {
    for (int e : model.nonlinear_elements()) twist_rows_.push_back(model.twist_row(e).transpose());
    witnesses_.resize(twist_rows_.size());
  }
  int n_states() const { return 2 * n_; }
  int n_roots() const { return 2 * static_cast<int>(twist_rows_.size()); }  // at most two witnesses per element
  const clunk::Configuration& configuration() const { return config_; }
  const clunk::BoundaryWitness& witness(int root) const {
    return witnesses_[static_cast<std::size_t>(root / 2)][static_cast<std::size_t>(root % 2)];
  }

  void set_excitation(const clunk::Excitation& excitation) { excitation_ = &excitation; }
  // K, C and f of `config`: A = [-J^-1 K, -J^-1 C], and the witnesses of each nonlinear element's piece.
  void set_configuration(const clunk::Configuration& config) {
    config_ = config;
    A_.leftCols(n_).noalias() = -(inv_J_per_kg_m2_.asDiagonal() * model_->stiffness(config));
    A_.rightCols(n_).noalias() = -(inv_J_per_kg_m2_.asDiagonal() * model_->damping(config));
    offsets_N_m_ = model_->offsets(config);
    const std::vector<int>& nl = model_->nonlinear_elements();
    for (std::size_t i = 0; i < nl.size(); ++i)
      witnesses_[i] = model_->witnesses(nl[i], config.state[static_cast<std::size_t>(nl[i])]);
    update_forcing();
  }
  // The excitation piece that starts at `piece_start_s` (the case's t_begin or a ramp corner).
  void set_piece(double piece_start_s) {
    excitation_->affine_on_piece(piece_start_s, piece_start_s, u0_N_m_, u1_N_m_s_);
    piece_start_s_ = piece_start_s;
    update_forcing();
  }

  static int rhs(sunrealtype t_s, N_Vector x, N_Vector xdot, void* data) {
    const auto& s = *static_cast<const PiecewiseSystem*>(data);
    const Eigen::Map<const Eigen::VectorXd> y(N_VGetArrayPointer(x), 2 * s.n_);
    Eigen::Map<Eigen::VectorXd> f(N_VGetArrayPointer(xdot), 2 * s.n_);
    f.head(s.n_) = y.tail(s.n_);
    f.tail(s.n_).noalias() = s.A_ * y;
    f.tail(s.n_) += s.accel0_rad_s2_ + (t_s - s.piece_start_s_) * s.accel1_rad_s3_;
    return 0;
  }
  static int jacobian(sunrealtype, N_Vector, N_Vector, SUNMatrix jac, void* data, N_Vector, N_Vector, N_Vector) {
    const auto& s = *static_cast<const PiecewiseSystem*>(data);
    Eigen::Map<Eigen::MatrixXd> d(SUNDenseMatrix_Data(jac), 2 * s.n_, 2 * s.n_);  // column-major, as SUNDIALS
    d.topRows(s.n_).setZero();
    d.topRightCorner(s.n_, s.n_).setIdentity();
    d.bottomRows(s.n_) = s.A_;
    return 0;
  }
  static int roots(sunrealtype, N_Vector x, sunrealtype* g, void* data) {
    const auto& s = *static_cast<const PiecewiseSystem*>(data);
    const Eigen::Map<const Eigen::VectorXd> theta(N_VGetArrayPointer(x), s.n_);
    for (std::size_t i = 0; i < s.twist_rows_.size(); ++i) {
      const double psi_rad = s.twist_rows_[i].dot(theta);
      for (std::size_t k = 0; k < 2; ++k) g[2 * i + k] = k < s.witnesses_[i].size() ? s.witnesses_[i][k].value(psi_rad) : 1.0;
    }
    return 0;
  }

 private:
  void update_forcing() {
    if (u0_N_m_.size() != n_ || offsets_N_m_.size() != n_) return;  // until both the piece and the configuration are set
    accel0_rad_s2_ = inv_J_per_kg_m2_.cwiseProduct(u0_N_m_ + offsets_N_m_);
    accel1_rad_s3_ = inv_J_per_kg_m2_.cwiseProduct(u1_N_m_s_);
  }

  const clunk::Model* model_;
  const clunk::Excitation* excitation_ = nullptr;
  int n_;
  Eigen::VectorXd inv_J_per_kg_m2_;
  Eigen::MatrixXd A_;  // n x 2n, s^-2 and s^-1
  Eigen::VectorXd offsets_N_m_, u0_N_m_, u1_N_m_s_;
  double piece_start_s_ = 0.0;
  Eigen::VectorXd accel0_rad_s2_, accel1_rad_s3_;  // J^-1 (u0 + f) and J^-1 u1
  std::vector<Eigen::VectorXd> twist_rows_;        // psi = g . theta, per nonlinear element
  std::vector<std::vector<clunk::BoundaryWitness>> witnesses_;
  clunk::Configuration config_;
};

struct MapCase {
  int j = 0, k = 0;  // 1-based, as clunk::run_map
  clunk::Scene scene;
  clunk::InitialState initial;
  std::vector<double> stops_s;     // ramp corners inside (t_begin, t_end), then t_end
  std::vector<Event> exact;        // clunk::simulate's events
  std::vector<Event> cvode = {};   // this program's
};

struct Counters {
  long steps = 0, rhs_evals = 0, jac_evals = 0, lu_setups = 0, root_evals = 0, restarts = 0;
};

// One CVODE instance, reused for every case and event (CVodeReInit).
class Cvode {
 public:
  Cvode(PiecewiseSystem& sys, const MapCase& first, double rtol, double atol) : sys_(&sys) {
    check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
    x_ = check_ptr(N_VNew_Serial(sys.n_states(), ctx_), "N_VNew_Serial");
    load(first.initial);
    mem_ = check_ptr(CVodeCreate(CV_BDF, ctx_), "CVodeCreate");
    check(CVodeInit(mem_, PiecewiseSystem::rhs, first.scene.t_begin_s, x_), "CVodeInit");
    check(CVodeSStolerances(mem_, rtol, atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, &sys), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(mem_, 100'000'000L), "CVodeSetMaxNumSteps");
    jac_ = check_ptr(SUNDenseMatrix(sys.n_states(), sys.n_states(), ctx_), "SUNDenseMatrix");
    ls_ = check_ptr(SUNLinSol_Dense(x_, jac_, ctx_), "SUNLinSol_Dense");
    check_ls(CVodeSetLinearSolver(mem_, ls_, jac_), "CVodeSetLinearSolver");
    check_ls(CVodeSetJacFn(mem_, PiecewiseSystem::jacobian), "CVodeSetJacFn");
    check(CVodeRootInit(mem_, sys.n_roots(), PiecewiseSystem::roots), "CVodeRootInit");
    std::vector<int> down(static_cast<std::size_t>(sys.n_roots()), -1);  // only w decreasing through 0
    if (!down.empty()) check(CVodeSetRootDirection(mem_, down.data()), "CVodeSetRootDirection");
    found_.resize(down.size());
  }
  ~Cvode() {
    CVodeFree(&mem_);
    SUNLinSolFree(ls_);
    SUNMatDestroy(jac_);
    N_VDestroy(x_);
    SUNContext_Free(&ctx_);
  }
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  // Integrates one case from its initial state to t_end; returns its events.
  std::vector<Event> run(const MapCase& c, Counters& total) {
    const clunk::Model& m = *c.scene.model;
    sys_->set_excitation(c.scene.excitation);
    sys_->set_configuration(c.initial.config ? *c.initial.config : m.configuration_for(c.initial.theta_rad));
    double t_s = c.scene.t_begin_s;
    sys_->set_piece(t_s);
    load(c.initial);
    restart(t_s, total);
    std::vector<Event> events;
    for (std::size_t i = 0; i < c.stops_s.size(); ++i) {
      const double stop_s = c.stops_s[i];
      while (t_s < stop_s) {
        check(CVodeSetStopTime(mem_, stop_s), "CVodeSetStopTime");
        const int flag = check(CVode(mem_, stop_s, x_, &t_s, CV_NORMAL), "CVode");
        if (flag != CV_ROOT_RETURN) break;  // CV_TSTOP_RETURN / CV_SUCCESS: t_s == stop_s
        check(CVodeGetRootInfo(mem_, found_.data()), "CVodeGetRootInfo");
        clunk::Configuration next = sys_->configuration();
        for (int r = 0; r < sys_->n_roots(); ++r) {
          if (found_[static_cast<std::size_t>(r)] == 0) continue;
          const int e = m.nonlinear_elements()[static_cast<std::size_t>(r / 2)];
          auto& state = next.state[static_cast<std::size_t>(e)];
          if (state != sys_->configuration().state[static_cast<std::size_t>(e)]) continue;  // one change per element
          const std::int8_t to = sys_->witness(r).to;
          events.push_back({t_s, e, state, to});
          state = to;
        }
        sys_->set_configuration(next);
        restart(t_s, total);
      }
      if (i + 1 < c.stops_s.size()) {  // a ramp corner: the next affine piece of u
        sys_->set_piece(stop_s);
        restart(t_s, total);
      }
    }
    add_counters(total);
    return events;
  }

 private:
  void load(const clunk::InitialState& x0) {
    Eigen::Map<Eigen::VectorXd> x(N_VGetArrayPointer(x_), sys_->n_states());
    x << x0.theta_rad, x0.omega_rad_s;
  }
  // CVODE's counters start again from zero at every CVodeReInit: they are added to the totals before each
  // restart and at the end of a case (counted_ keeps an interval from being added twice).
  void restart(double t_s, Counters& total) {
    add_counters(total);
    check(CVodeReInit(mem_, t_s, x_), "CVodeReInit");
    ++total.restarts;
    counted_ = false;
  }
  void add_counters(Counters& total) {
    if (counted_) return;
    long steps = 0, rhs = 0, g = 0, setups = 0, jac = 0;
    check(CVodeGetNumSteps(mem_, &steps), "CVodeGetNumSteps");
    check(CVodeGetNumRhsEvals(mem_, &rhs), "CVodeGetNumRhsEvals");
    check(CVodeGetNumGEvals(mem_, &g), "CVodeGetNumGEvals");
    check(CVodeGetNumLinSolvSetups(mem_, &setups), "CVodeGetNumLinSolvSetups");
    check_ls(CVodeGetNumJacEvals(mem_, &jac), "CVodeGetNumJacEvals");
    total.steps += steps;
    total.rhs_evals += rhs;
    total.root_evals += g;
    total.lu_setups += setups;
    total.jac_evals += jac;
    counted_ = true;
  }

  PiecewiseSystem* sys_;
  SUNContext ctx_ = nullptr;
  N_Vector x_ = nullptr;
  SUNMatrix jac_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  void* mem_ = nullptr;
  std::vector<int> found_;
  bool counted_ = true;  // the counters since the last CVodeReInit are in the totals
};

bool same_sequence(const std::vector<Event>& a, const std::vector<Event>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const Event& x, const Event& y) {
    return x.element == y.element && x.from == y.from && x.to == y.to;
  });
}

void print_event(const char* who, const std::vector<Event>& ev, std::size_t i) {
  if (i < ev.size())
    std::fprintf(stderr, "  %s #%zu: t = %.12f s element %d %d -> %d\n", who, i, ev[i].t_s, ev[i].element, ev[i].from,
                 ev[i].to);
  else std::fprintf(stderr, "  %s #%zu: (none)\n", who, i);
}

}  // namespace

int main(int argc, char** argv) {
  double rtol = 1e-9;
  if (argc > 2 || (argc == 2 && !(std::sscanf(argv[1], "%lf", &rtol) == 1 && rtol > 0.0 && rtol < 1.0))) {
    std::fprintf(stderr, "usage: clunk_cvode_map [RTOL]   (0 < RTOL < 1, default 1e-9)\n");
    return 2;
  }
  const double atol = rtol * 1e-3;
  constexpr int kRepetitions = 3;

  // The map exactly as clunk::run_map forms it: row-major (j, k), dTm = -ratio Tm, scene.with_ramp.
  const clunk::Scene base = clunk::paper_scene();
  if (!base.model->friction_elements().empty()) {
    std::fprintf(stderr, "clunk_cvode_map: the scene has friction, which this reference leaves out\n");
    return 2;
  }
  const clunk::MapGrid grid = base.map_Tm_N_m.empty() ? clunk::paper_map_grid() : clunk::MapGrid{base.map_Tm_N_m, base.map_ratios};
  const std::size_t nk = grid.ratios.size(), n_cases = grid.Tm_N_m.size() * nk;
  std::vector<MapCase> cases;
  clunk::Workspace ws(*base.model);
  for (std::size_t i = 0; i < n_cases; ++i) {
    const double Tm_N_m = grid.Tm_N_m[i / nk];
    MapCase c{static_cast<int>(i / nk) + 1, static_cast<int>(i % nk) + 1,
              base.with_ramp(Tm_N_m, -grid.ratios[i % nk] * Tm_N_m), {}, {}, {}};
    c.initial = c.scene.initial_state();
    for (double b : c.scene.excitation.breakpoints())
      if (b > c.scene.t_begin_s && b < c.scene.t_end_s) c.stops_s.push_back(b);
    c.stops_s.push_back(c.scene.t_end_s);
    c.exact = clunk::simulate(c.scene, {}, &ws).events();
    cases.push_back(std::move(c));
  }
  // Context only (not in the CSV): the exact solver on the same 45 cases, CPU, best of 3, one workspace.
  double exact_cpu_s = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < kRepetitions; ++rep) {
    const double t0 = cpu_time_s();
    for (const MapCase& c : cases) (void)clunk::simulate(c.scene, {}, &ws);
    exact_cpu_s = std::min(exact_cpu_s, cpu_time_s() - t0);
  }

  // The measurement: CVODE on all cases, best of 3 CPU times.
  PiecewiseSystem sys(*base.model);
  Cvode cvode(sys, cases.front(), rtol, atol);
  double cvode_cpu_s = std::numeric_limits<double>::infinity();
  Counters counters;
  for (int rep = 0; rep < kRepetitions; ++rep) {
    Counters run_counters;
    const double t0 = cpu_time_s();
    for (MapCase& c : cases) c.cvode = cvode.run(c, run_counters);
    cvode_cpu_s = std::min(cvode_cpu_s, cpu_time_s() - t0);
    counters = run_counters;  // identical in every repetition
  }

  // Comparison with the exact events.
  int exact_sequences = 0;
  std::size_t exact_events = 0;
  double max_err_s = 0.0;
  for (const MapCase& c : cases) {
    exact_events += c.exact.size();
    if (same_sequence(c.exact, c.cvode)) {
      ++exact_sequences;
      for (std::size_t i = 0; i < c.exact.size(); ++i) max_err_s = std::max(max_err_s, std::abs(c.cvode[i].t_s - c.exact[i].t_s));
      continue;
    }
    std::size_t i = 0;
    while (i < c.exact.size() && i < c.cvode.size() && same_sequence({c.exact[i]}, {c.cvode[i]})) ++i;
    std::fprintf(stderr, "M(%d,%d): exact %zu events, CVODE %zu; first difference at event %zu:\n", c.j, c.k,
                 c.exact.size(), c.cvode.size(), i);
    print_event("exact", c.exact, i);
    print_event("CVODE", c.cvode, i);
  }
  if (exact_sequences == 0) max_err_s = std::numeric_limits<double>::quiet_NaN();

  std::printf("%g,%g,%zu,%d,%.3e,%.4f,%ld,%ld\n", rtol, atol, cases.size(), exact_sequences, max_err_s, cvode_cpu_s,
              counters.steps, counters.rhs_evals);
  std::fflush(stdout);
  std::fprintf(stderr,
               "CVODE BDF (dense, analytic Jacobian, rootfinding), rtol %g, atol %g: %d of %zu cases reproduce the "
               "exact event sequence (%zu exact events in all); largest event-time error %.3e s over those cases.\n"
               "CVODE CPU %.4f s for all cases (best of %d); per repetition %ld steps, %ld RHS, %ld Jacobian evaluations, "
               "%ld LU setups, %ld root-function evaluations, %ld restarts.\n"
               "clunk exact solver, same cases: %.4f s CPU (best of %d; simulate calls only).\n",
               rtol, atol, exact_sequences, cases.size(), exact_events, max_err_s, cvode_cpu_s, kRepetitions,
               counters.steps, counters.rhs_evals, counters.jac_evals, counters.lu_setups, counters.root_evals,
               counters.restarts, exact_cpu_s, kRepetitions);
  return 0;
}
