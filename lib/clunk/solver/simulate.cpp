#include "clunk/util/number_text.hpp"
#include "clunk/solver/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/solver/event_locator.hpp"
#include "clunk/solver/visit_depth_observer.hpp"
#include "clunk/model/state_space.hpp"

namespace clunk {

bool SimulationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const std::string range = " (beyond it double precision cannot resolve event times to 1e-10 s)";
  if (!(std::abs(t_begin_s) <= kMaxAbsTime_s))
    return fail("t_begin = " + number_text(t_begin_s) + ". Violated constraint: |t_begin| <= " + number_text(kMaxAbsTime_s) + range);
  if (!(std::abs(t_end_s) <= kMaxAbsTime_s))
    return fail("t_end = " + number_text(t_end_s) + ". Violated constraint: |t_end| <= " + number_text(kMaxAbsTime_s) + range);
  if (!(t_end_s > t_begin_s))
    return fail("t_end = " + number_text(t_end_s) + ". Violated constraint: t_end > t_begin = " + number_text(t_begin_s));
  if (!(event_time_tol_s > 0.0) || !(event_time_tol_s < 1e-3))
    return fail("event_time_tol = " + number_text(event_time_tol_s) + ". Violated constraint: 0 < event_time_tol < 1e-3");
  if (!(scan_step_s >= 0.0) || !std::isfinite(scan_step_s))
    return fail("scan_step = " + number_text(scan_step_s) + ". Violated constraint: scan_step >= 0");
  if (max_events == 0) return fail("max_events = 0. Violated constraint: max_events > 0");
  if (max_scan_intervals == 0) return fail("max_scan_intervals = 0. Violated constraint: max_scan_intervals > 0");
  if (max_decomposition_bytes == 0)
    return fail("max_decomposition_bytes = 0. Violated constraint: max_decomposition_bytes > 0");
  if (visit_depth_element < -1)
    return fail("visit_depth_element = " + std::to_string(visit_depth_element) +
                ". Violated constraint: visit_depth_element >= -1 (-1: none)");
  if (max_events_per_instant < 1)
    return fail("max_events_per_instant = " + std::to_string(max_events_per_instant) +
                ". Violated constraint: max_events_per_instant >= 1");
  return true;
}

Workspace::Workspace(const Model& model, SpectralPropagator::Eigensolver eigensolver)
    : model_(&model),
      eigensolver_(eigensolver),
      w0_(velocity_scale(model)),
      each_(SpectralPropagator::memory_bytes(model)),
      locator_(std::make_unique<EventLocator>()) {}
Workspace::~Workspace() = default;

std::shared_ptr<const SpectralPropagator> Workspace::propagator(const Configuration& config, std::size_t max_bytes) {
  const std::uint64_t k = model_->key(config);
  if (auto it = index_.find(k); it != index_.end()) {
    lru_.splice(lru_.begin(), lru_, it->second);
    ++hits_;
    return it->second->propagator;
  }
  if (each_ > max_bytes)
    throw NumericalError("decomposition memory cap: one decomposition of a " + std::to_string(model_->n_inertias()) +
                         "-inertia model (configuration " + model_->describe(config) + ") needs " +
                         std::to_string(each_) + " bytes, more than max_decomposition_bytes = " +
                         std::to_string(max_bytes));
  std::shared_ptr<const SpectralPropagator> p;
  if (auto it = evicted_.find(k); it != evicted_.end()) {
    p = it->second.lock();  // evicted, but a Solution still holds it: take it back
    evicted_.erase(it);
  }
  if (p) {
    ++hits_;
  } else {
    p = std::make_shared<const SpectralPropagator>(*model_, config, w0_, SpectralPropagator::Method::automatic, eigensolver_);
    ++decompositions_;
  }
  insert(k, p, max_bytes);
  return p;
}

void Workspace::insert(std::uint64_t key, std::shared_ptr<const SpectralPropagator> p, std::size_t max_bytes) {
  while (!lru_.empty() && bytes_ + each_ > max_bytes) {
    Entry& last = lru_.back();
    if (last.propagator.use_count() > 1) evicted_.emplace(last.key, last.propagator);
    index_.erase(last.key);
    lru_.pop_back();
    bytes_ -= each_;
    ++evictions_;
  }
  // Forget evicted entries that nobody holds any more (amortised: only when the list has doubled).
  if (evicted_.size() > 2 * lru_.size() + 64)
    std::erase_if(evicted_, [](const auto& e) { return e.second.expired(); });
  lru_.push_front({key, std::move(p)});
  index_.emplace(key, lru_.begin());
  bytes_ += each_;
  peak_bytes_ = std::max(peak_bytes_, bytes_);
}

void Workspace::recycle(Solution&& solution) {
  std::vector<Segment>& segs = solution.segments_;
  if (segs.empty()) return;
  const Segment& s = segs.front();
  const std::size_t each = sizeof(Segment) +
                           static_cast<std::size_t>(s.coeffs.c0.size() + s.coeffs.b0.size() + s.coeffs.b1.size()) *
                               sizeof(std::complex<double>) +
                           static_cast<std::size_t>(s.u0_N_m.size() + s.u1_N_m_s.size()) * sizeof(double);
  const std::size_t keep = (std::size_t{16} << 20) / each;
  for (Segment& sg : segs) {
    if (spare_.size() >= keep) break;
    sg.propagator.reset();
    spare_.push_back(std::move(sg));
  }
  segs.clear();
}

Segment Workspace::spare_segment() {
  if (spare_.empty()) return Segment{};
  Segment s = std::move(spare_.back());
  spare_.pop_back();
  return s;
}

namespace {

// Boundary ids of the friction witnesses, for the "crossed at this instant" bookkeeping.
constexpr int kSlipEnd = -1, kBreakPositive = -2, kBreakNegative = -3;

// The witnesses of a segment, into `out`: the breakpoints of every nonlinear element's piece, and for
// every friction element either its twist rate (slipping) or its stuck torque against +-T_f (u0, u1: the
// segment's external torque and its slope, N m and N m/s). Returns them, the first elements of `out`, which
// only grows: its elements are reused (their rows' and kernels' storage stays allocated from segment to
// segment, also across one with fewer witnesses).
std::span<Witness> witnesses_for(const Model& model, const SpectralPropagator& prop, const Eigen::VectorXd& u0,
                                 const Eigen::VectorXd& u1, std::vector<Witness>& out) {
  std::size_t count = 0;
  const auto add = [&](int e, double sigma, double kappa, double kappa1, std::int8_t to, int boundary, WitnessKind kind) -> Witness& {
    if (count == out.size()) out.emplace_back();
    Witness& w = out[count++];
    w.element = e;
    w.sigma = sigma;
    w.kappa = kappa;
    w.kappa1 = kappa1;
    w.to = to;
    w.boundary = boundary;
    w.kind = kind;
    w.kernel_locator = nullptr;
    w.kernel_id = 0;
    return w;
  };
  const int n = model.n_inertias();
  for (int e : model.nonlinear_elements()) {
    const std::size_t first = count;
    BoundaryWitness bws[2];
    const int nb = model.witnesses(e, prop.config().state[static_cast<std::size_t>(e)], bws);
    for (const BoundaryWitness& bw : std::span<const BoundaryWitness>(bws, static_cast<std::size_t>(nb))) {
      Witness& w = add(e, bw.sigma, bw.kappa_rad, 0.0, bw.to, bw.boundary, WitnessKind::piece);
      if (count - 1 == first) prop.twist_functional(model, e, w.p);
      else w.p = out[first].p;
    }
  }
  for (int e : model.friction_elements()) {
    const std::int8_t s = Model::friction_state(prop.config(), e);
    const double Tf = model.element(e).friction_N_m;
    if (s != kStick) {
      // psi_dot = w0 g . (theta_dot / w0): the velocity half of the balanced state.
      Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(2 * n);
      g.tail(n) = prop.w0() * model.twist_row(e);
      add(e, s > 0 ? 1.0 : -1.0, 0.0, 0.0, kStick, kSlipEnd, WitnessKind::slip_end).p = prop.functional(g);
      continue;
    }
    const auto j = static_cast<int>(std::find(prop.stuck().begin(), prop.stuck().end(), e) - prop.stuck().begin());
    const Eigen::RowVectorXd v = prop.stick_input(j);
    const double l0 = v.dot(u0 + prop.offsets()), l1 = v.dot(u1);
    add(e, -1.0, Tf - l0, -l1, kSlipPositive, kBreakPositive, WitnessKind::breakaway).p = prop.stick_row(j);
    add(e, 1.0, Tf + l0, l1, kSlipNegative, kBreakNegative, WitnessKind::breakaway).p = prop.stick_row(j);
  }
  return {out.data(), count};
}

// Fires witness w of element e at time t: the configuration `next` takes its new state and the event is
// recorded, with the crossed boundaries. A friction element that sticks and breaks away again at the same
// instant (slip+ -> stick -> slip-: the torque to stick exceeds T_f) is one event, slip+ -> slip-; a
// round trip to the same state is none.
void fire(const Witness& w, double t, const Configuration& before, Configuration& next, std::vector<Event>& events,
          std::vector<std::pair<int, int>>& crossed) {
  const int e = w.element;
  const auto i = static_cast<std::size_t>(e);
  crossed.emplace_back(e, w.boundary);
  if (w.kind == WitnessKind::piece) {
    events.push_back({t, e, before.state[i], w.to});
    next.state[i] = w.to;
    return;
  }
  if (next.friction.empty()) next.friction.assign(before.state.size(), kStick);
  const std::int8_t from = Model::friction_state(before, e);
  next.friction[i] = w.to;
  // A stuck element that breaks away starts its slip with psi_dot = 0: its slip witness starts on its boundary.
  if (w.kind == WitnessKind::breakaway) crossed.emplace_back(e, kSlipEnd);
  if (!events.empty() && events.back().friction && events.back().element == e && events.back().t_s == t &&
      events.back().to == kStick) {
    if (events.back().from == w.to) events.pop_back();
    else events.back().to = w.to;
    return;
  }
  events.push_back({t, e, from, w.to, true});
}

enum class StartClass { safe, clamped, immediate };

// The shift of a witness that holds on its boundary: its rounding scale (and its value if that is below zero),
// so that w(0) > 0 for the event search. Where every term of the witness is zero (a body at rest on a curve
// point at psi = 0, a stuck torque exactly at T_f, nothing moving them: kappa and every modal coordinate
// it sees are 0) that scale is 0 and w stays exactly 0, which the search reads as a crossing at the end of
// its first interval; the smallest normal double is the shift there. Elsewhere the shift is as it is.
double hold_shift(double shift, double w0) {
  if (w0 + shift > 0.0) return shift;
  return shift + std::max(std::numeric_limits<double>::min(), 4.0 * std::numeric_limits<double>::epsilon() * std::abs(w0));
}

// Enumerated up to this many friction elements at zero rate at one instant (3^5 = 243 candidates); beyond, the
// least-index rule, at most kMaxPivotsPerElement changes per element.
constexpr std::size_t kMaxEnumerated = 5, kMaxPivotsPerElement = 8;

// The friction states in the order a candidate takes them: 0 the state `from` itself, 1 and 2 the other two,
// stick before slip+ before slip-.
std::int8_t other_friction_state(std::int8_t from, int digit) {
  if (digit == 0) return from;
  int k = 0;
  for (const std::int8_t s : {kStick, kSlipPositive, kSlipNegative})
    if (s != from && ++k == digit) return s;
  return from;
}

// Rounding scale of Re(p v): the magnitude of the terms of the sum, times a safety factor.
// |p_j| |v_j| as sqrt(|p_j|^2 |v_j|^2): one square root, not two hypot calls (the scale is a bound with a
// factor 64 of margin, so the ulp between the two forms does not matter); std::abs where the squares could
// leave the range of doubles.
double rounding_scale(const Eigen::RowVectorXcd& p, const Eigen::VectorXcd& v) {
  double sum = 0.0;
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    const double a = std::norm(p(j)), b = std::norm(v(j));
    const bool in_range = a < 1e280 && b < 1e280 && (a > 1e-280 || a == 0.0) && (b > 1e-280 || b == 0.0);
    sum += in_range ? std::sqrt(a * b) : std::abs(p(j)) * std::abs(v(j));
  }
  return 64.0 * std::numeric_limits<double>::epsilon() * sum;
}

// Sign of a witness "just after" the segment start (see simulate.hpp). A witness within the event-time
// tolerance (or rounding) of zero is on its boundary and takes the sign of its first derivative that is not
// rounding noise; a witness of the boundary crossed at this very instant (`on_boundary`) is zero by
// construction, so only its direction counts (no ping-pong). A witness that holds on its boundary (heading
// in, or resting with every derivative zero) is shifted by its rounding scale for this segment.
// `rate` bounds |lambda| of the configuration: a derivative's rounding is at most rate times its value's.
// Derivatives beyond the second come from SpectralPropagator::next_derivative, up to `max_order`, so that a
// witness at rest on its boundary whose motion starts at a higher order (an unloaded branch set moving by a
// ramp through springs and dampers: w ~ tau^3, tau^5, ...) is decided at once, not when it has drifted past
// its rounding scale. `input_rounding` is that of the witness's acceleration term from the input: the
// accelerations J^-1 (u + offsets + stuck torques) are sums whose terms cancel where a load balances a
// friction torque, and the modal rounding scales, formed from the cancelled result, do not see it (a
// clearance at rest in contact without load while a friction element breaks away at its threshold read
// its rounding as motion, both ways in turn, until the event-storm cap). It adds to the second
// derivative's scale of a twist witness, to the first's of a slip's.
StartClass classify_start(Witness& w, const Sample& s, const SpectralPropagator& prop, double tol, bool on_boundary,
                          int max_order, double input_rounding) {
  const double rate = prop.max_rate();
  const double w0 = EventLocator::value(w, s);
  const double d0 = EventLocator::rate(w, s);
  const double d2 = EventLocator::curvature(w, s);
  const double r0 = 64.0 * std::numeric_limits<double>::epsilon() * std::abs(w.kappa) + rounding_scale(w.p, s.c);
  const double zero = tol * std::abs(d0) + tol * tol * std::abs(d2) + r0;
  if (!on_boundary) {
    if (w0 > zero) return StartClass::safe;
    if (w0 < -zero) return StartClass::immediate;
  }
  // On its boundary: the derivatives' rounding scales decide which one is not noise.
  const bool reads_speed = w.kind == WitnessKind::slip_end;
  const double r1 = rounding_scale(w.p, s.cdot) + rate * r0 + (reads_speed ? input_rounding : 0.0);
  double rk = rounding_scale(w.p, s.cddot) + rate * r1 + (w.kind == WitnessKind::piece ? input_rounding : 0.0);
  double dir = 0.0;
  if (std::abs(d0) > r1 && std::abs(d0) > tol * std::abs(d2)) {
    dir = d0;
  } else if (std::abs(d2) > rk) {
    dir = d2;
  } else {
    Eigen::VectorXcd ck = s.cddot, next;
    for (int k = 3; k <= max_order && dir == 0.0; ++k) {
      prop.next_derivative(ck, next);
      ck.swap(next);
      const double dk = w.sigma * real_dot(w.p, ck);
      rk = rounding_scale(w.p, ck) + rate * rk;
      if (std::abs(dk) > rk) dir = dk;
    }
  }
  if (dir < 0.0) return StartClass::immediate;
  w.kappa += hold_shift(r0 + std::max(0.0, -w0), w0);
  return StartClass::clamped;
}


// The checks of simulate's arguments (InputError), before any work.
void check_arguments(const Model& model, const Excitation& excitation, const InitialState& initial,
                     const SimulationOptions& opt) {
  std::string err;
  if (!opt.IsValid(&err)) throw InputError("options", "simulation", err);
  const int n = model.n_inertias();
  if (initial.theta_rad.size() != n || initial.omega_rad_s.size() != n)
    throw InputError("initial", "theta/omega", "must have one entry per inertia (" + std::to_string(n) + ")");
  if (!initial.theta_rad.allFinite() || !initial.omega_rad_s.allFinite())
    throw InputError("initial", "theta/omega", "must be finite");
  if (excitation.n_inertias() != n) throw InputError("excitation", "inertia", "excitation built for another model");
  // Angles so large that a twist cannot resolve the smallest clearance make the problem meaningless.
  const double max_angle = model.max_resolvable_angle_rad();
  const double reach = initial.theta_rad.cwiseAbs().maxCoeff() +
                       initial.omega_rad_s.cwiseAbs().maxCoeff() * (opt.t_end_s - opt.t_begin_s);
  if (!(reach <= max_angle))
    throw InputError("initial", "theta/omega",
                     "|theta| + |omega| (t_end - t_begin) reaches " + number_text(reach) + " rad, beyond " +
                         number_text(max_angle) + " rad, where double precision can no longer resolve the clearance");
}

// The configuration the run starts in: the initial state's, or that of its angles. A friction element
// starts stuck unless its initial twist rate is not zero: then it slips that way.
Configuration initial_configuration(const Model& model, const InitialState& initial) {
  Configuration config = initial.config ? *initial.config : model.configuration_for(initial.theta_rad);
  if (static_cast<int>(config.state.size()) != model.n_elements())
    throw InputError("initial", "config", "must have one state per element");
  if (!model.friction_elements().empty()) {
    if (config.friction.empty()) config.friction.assign(config.state.size(), kStick);
    if (config.friction.size() != config.state.size())
      throw InputError("initial", "config", "must have one friction state per element");
    for (int e : model.friction_elements()) {
      const double rate = model.twist(e, initial.omega_rad_s);
      if (rate != 0.0) config.friction[static_cast<std::size_t>(e)] = rate > 0.0 ? kSlipPositive : kSlipNegative;
    }
  }
  return config;
}

// One run of the exact solver: the main loop (run) in its phases, and the state they share. Each
// iteration of the loop is one segment:
//   start_segment  at t: the state projected onto the configuration's modes, each witness classified at the
//                  start, those that leave their state at this instant fired, again until none does;
//   scan           the certified search of the segment for its first crossing, up to t_stop;
//   end_segment    the state at the segment's end (the crossing, or t_stop), checked, and the segment stored;
//   fire_crossing  the crossing's change of configuration;
// and summarize makes the Solution once t reaches the end time. The observers see each phase
// (segment_observer.hpp). Preconditions of the constructor: check_arguments passed, `config` from
// initial_configuration.
class ExactRun {
 public:
  ExactRun(std::shared_ptr<const Model> model, const Excitation& excitation, const InitialState& initial,
           Configuration config, const SimulationOptions& opt, Workspace& workspace,
           std::vector<SegmentObserver*> observers, std::chrono::steady_clock::time_point wall0);
  Solution run();

 private:
  struct Crossing {
    double tau;
    std::size_t witness;
  };

  // Phases of one segment.
  Segment start_segment();
  bool classify_start_witnesses(const SpectralPropagator& p);
  bool hold_new_slip(std::size_t i, const SpectralPropagator& p);
  void fire_immediate();
  std::optional<Crossing> scan(const Segment& seg, double t_stop);
  void end_segment(Segment& seg, const std::optional<Crossing>& crossing, double t_stop);
  void fire_crossing(const Crossing& crossing);
  Solution summarize();

  // Their parts.
  void begin_segment(Segment& sg, bool prepare_kernels);
  void fire_witness(const Witness& w, const Configuration& before, Configuration& next);
  bool on_boundary(const Witness& w) const;
  bool broke_away(int e) const;
  double input_rounding(int e) const;
  void count_change();
  void count_pass();
  bool friction_changed_now(int e) const;
  bool several_friction_changes() const;
  void merge_instant_friction_events();
  bool at_zero_rate(int e) const;
  std::optional<std::pair<int, std::int8_t>> first_inconsistent(const Configuration& c, Segment& sg);
  bool resolve_friction(Segment& sg);
  bool find_consistent_friction(Configuration& c, Segment& sg);
  void record_net_friction_changes(const Configuration& c);
  template <class F>
  void notify(F&& call);

  std::shared_ptr<const Model> model_ptr;
  const Model& model;
  const Excitation& excitation;
  const SimulationOptions& opt;
  Workspace* workspace;
  EventLocator& loc;
  std::vector<SegmentObserver*> observers;
  const std::chrono::steady_clock::time_point wall0;
  const int n;
  const double w0, tol, max_angle;
  const Eigen::VectorXd Jinv;
  // The workspace's and the locator's counters at the start: the summary counts this run's.
  const std::size_t decomp0, hits0, evict0, eval0, iter0, unresolved0;

  std::vector<double> bps;  // the excitation's breakpoints inside (t_begin, t_end)
  std::size_t next_bp = 0;  // the first of them after t
  double piece_start = 0.0;  // the breakpoint that starts the excitation piece at t (or t_begin)
  double t;
  Eigen::VectorXd x;  // (theta, theta_dot) at t
  Configuration config;
  std::vector<Segment> segments;
  std::vector<Event> events;
  SolverSummary summary;
  // (element, boundary side) pairs crossed at the current instant.
  std::vector<std::pair<int, int>> crossed;
  // The observers' work on the locator, kept out of the summary's counters (they count the event search's,
  // so the whole Solution but what an observer annotates is the same with or without them).
  std::size_t observer_evaluations = 0, observer_iterations = 0, observer_unresolved = 0;

  std::size_t scan_budget;
  std::vector<Witness> wit_pool;  // storage of the segments' witnesses, reused across segments
  std::span<Witness> wits;        // the segment's witnesses
  std::vector<StartClass> start;
  Sample s0, b;  // samples of the segment start and of the scan (reused across segments)
  Sample interval_end;  // the end of a segment's last scan span, at its crossing (for the observers)
  ModalPoint end_pt;  // the state at each segment's end (storage reused)
  ModalPoint root_pt;  // the event search's point at the segment's first root, when it has one
  bool have_root_pt = false;
  Eigen::VectorXcd end_c, end_cd;
  Eigen::VectorXd scaled, accel;  // the balanced state and the input per inertia at a segment start (reused)
  Eigen::VectorXd residual;       // project_state's scratch
  Eigen::VectorXd accel_scale;    // |J^-1| (|u| + |offsets| + |stuck torques|) at a segment start (rad/s^2)
  Configuration next_config;      // the configuration a change leads to (storage reused)
  // Every run ends: contact changes are counted, with those a friction element undoes at the instant it
  // made them (fire merges them away, so they are not events), against max_events; and the passes at one
  // instant, with the segments that end where they began, against max_events_per_instant. Each such pass
  // would otherwise repeat the same state and cost only a scan interval (a cap of 2e7, and as many stored
  // segments, about 10 GB).
  std::size_t changes = 0;
  int instant_passes = 0;
  double instant_t = std::numeric_limits<double>::quiet_NaN();
  // Friction at one instant. The friction states just before it (each element's net change at the instant
  // is recorded against them).
  std::vector<std::int8_t> instant_friction;
  std::vector<std::size_t> immediate;  // the witnesses of a pass that leave their state at once
  double sequential_t = std::numeric_limits<double>::quiet_NaN();  // an instant left as its changes made it
  std::vector<int> zero_rate;  // the friction elements at zero twist rate at the instant
};

ExactRun::ExactRun(std::shared_ptr<const Model> model_in, const Excitation& excitation_in,
                   const InitialState& initial, Configuration config_in, const SimulationOptions& opt_in,
                   Workspace& workspace_in, std::vector<SegmentObserver*> observers_in,
                   std::chrono::steady_clock::time_point wall0_in)
    : model_ptr(std::move(model_in)),
      model(*model_ptr),
      excitation(excitation_in),
      opt(opt_in),
      workspace(&workspace_in),
      loc(workspace_in.locator()),
      observers(std::move(observers_in)),
      wall0(wall0_in),
      n(model.n_inertias()),
      w0(workspace_in.w0()),
      tol(opt.event_time_tol_s),
      max_angle(model.max_resolvable_angle_rad()),
      Jinv(model.J().cwiseInverse()),
      decomp0(workspace_in.decompositions()),
      hits0(workspace_in.hits()),
      evict0(workspace_in.evictions()),
      eval0(loc.evaluations()),
      iter0(loc.root_iterations()),
      unresolved0(loc.unresolved()),
      t(opt.t_begin_s),
      x(2 * n),
      config(std::move(config_in)),
      scan_budget(opt.max_scan_intervals) {
  workspace->reset_peak();
  for (double bp : excitation.breakpoints())
    if (bp > opt.t_begin_s && bp < opt.t_end_s) bps.push_back(bp);
  x << initial.theta_rad, initial.omega_rad_s;
  instant_friction = config.friction;
}

// The loop in the manner of Drake's Simulator::AdvanceTo: one segment per iteration, from t to its end, until
// the end time. Each phase leaves t, x and config describing the state at the start of the next.
Solution ExactRun::run() {
  while (true) {
    if (!(t == instant_t)) {
      instant_t = t;
      instant_passes = 0;
    }
    // The excitation piece of this segment is the one after the last breakpoint at or before t (t lands on
    // breakpoints exactly, so this comparison is exact).
    while (next_bp < bps.size() && bps[next_bp] <= t) ++next_bp;
    piece_start = next_bp > 0 ? bps[next_bp - 1] : opt.t_begin_s;
    Segment seg = start_segment();
    crossed.clear();
    const double t_stop = next_bp < bps.size() ? bps[next_bp] : opt.t_end_s;
    const std::optional<Crossing> crossing = scan(seg, t_stop);
    end_segment(seg, crossing, t_stop);
    if (crossing) fire_crossing(*crossing);
    if (t >= opt.t_end_s) break;
  }
  return summarize();
}

// Start of a segment at t (pre: t, x, config, piece_start set; crossed holds the boundaries crossed at t
// so far). Each pass projects x onto config's modes, classifies every witness at the start and fires those
// that leave their state at once; the passes end when none does (or the friction elements at zero rate
// are resolved together). Post: config holds at t, the returned segment is bound to the locator with its
// witnesses (wits) prepared and s0 sampled at its start; the observers have seen the instant's changes
// and the segment's start.
Segment ExactRun::start_segment() {
  Segment seg = workspace->spare_segment();
  while (true) {
    seg.propagator = workspace->propagator(config, opt.max_decomposition_bytes);
    const SpectralPropagator& p = *seg.propagator;
    summary.max_condition = std::max(summary.max_condition, p.condition());
    begin_segment(seg, true);
    const bool slip_ends_at_once = classify_start_witnesses(p);
    if (immediate.empty()) {
      // The changes of this instant are made. Where several friction elements changed, a slip they started
      // that would end at once means that, taken one at a time, they left friction states that do not hold:
      // all the friction elements at zero rate are resolved together instead (none holds: left as it is,
      // the slip ends at once).
      if (!slip_ends_at_once || t == sequential_t || !several_friction_changes()) {
        if (several_friction_changes()) merge_instant_friction_events();
        break;
      }
      if (!resolve_friction(seg)) sequential_t = t;
    } else {
      fire_immediate();
    }
    count_pass();
  }
  const double t_stop = next_bp < bps.size() ? bps[next_bp] : opt.t_end_s;
  notify([&](SegmentObserver& o) { o.on_segment_start({seg, config, x, t_stop, wits.data(), wits.size(), loc}); });
  return seg;
}

// Classifies each witness of the segment bound at t (pre: begin_segment); those that leave their state at
// once go to `immediate`, those held on their boundary are shifted (classify_start). Returns whether a slip
// that started at this instant by a breakaway would end at once.
bool ExactRun::classify_start_witnesses(const SpectralPropagator& p) {
  start.assign(wits.size(), StartClass::safe);
  immediate.clear();
  bool slip_ends_at_once = false;
  for (std::size_t i = 0; i < wits.size(); ++i) {
    if (wits[i].kind == WitnessKind::slip_end && broke_away(wits[i].element)) {
      slip_ends_at_once = hold_new_slip(i, p) || slip_ends_at_once;
      continue;
    }
    start[i] = classify_start(wits[i], s0, p, tol, on_boundary(wits[i]), 2 * n + 2, input_rounding(wits[i].element));
    if (start[i] == StartClass::immediate) immediate.push_back(i);
  }
  return slip_ends_at_once;
}

// A slip that starts at this instant by a breakaway holds: psi_dot = 0 and psi_ddot is the excess of the
// torque over T_f, zero at the breakaway and growing in the slip's direction (the breakaway witness's
// derivative decided it). Its sign here is rounding of that cancellation, not a reason to stick again. The
// witness (i) is shifted by its rounding scale, as any witness held on its boundary. Its rate psi_ddot is
// zero at a breakaway found by the scan, so a negative rate within its rounding is noise too: with the
// curvature d2 > 0 (the torque's slope) it dips to -d0^2/(2 d2) at tau = -d0/d2, and the shift is at least
// twice that. A slip that starts from rest has no rounding scale for its value (every modal coordinate its
// witness sees is zero), and a rate of -4e-14 rad/s^2 ended it at this very instant, again after each
// breakaway (a fuzz input that ran until the scan cap). The rate's rounding: of the modal sum (as
// classify_start), and of the accelerations J^-1 (u + offsets + stuck torques), whose terms cancel at the
// breakaway (-4e-14 against 6e-12). A rate beyond that is real: other elements changed at the same
// instant, and the slip would end at once (a random friction scene, checked against the located BDF); the
// return value says so. Where two or more friction elements changed, that means the changes, taken one at
// a time, left friction states that do not hold, and the instant is resolved together (resolve_friction).
bool ExactRun::hold_new_slip(std::size_t i, const SpectralPropagator& p) {
  Witness probe = wits[i];
  const bool ends_at_once = classify_start(probe, s0, p, tol, true, 2 * n + 2, input_rounding(wits[i].element)) ==
                            StartClass::immediate;
  const double d0 = EventLocator::rate(wits[i], s0), d2 = EventLocator::curvature(wits[i], s0);
  const double r0 = 64.0 * std::numeric_limits<double>::epsilon() * std::abs(wits[i].kappa) + rounding_scale(wits[i].p, s0.c);
  double dip = 0.0;
  if (d0 < 0.0 && d2 > 0.0) {
    const double r1 = rounding_scale(wits[i].p, s0.cdot) + p.max_rate() * r0 + input_rounding(wits[i].element);
    if (-d0 <= r1) dip = d0 * d0 / d2;
  }
  // A slip with every term zero (no rate, no acceleration, no change of either) holds as any witness at
  // rest on its boundary (hold_shift); one that starts moving keeps w(0) = 0, which the search's convexity
  // decides.
  const double v0 = EventLocator::value(wits[i], s0), shift = std::max(r0, dip) + std::max(0.0, -v0);
  wits[i].kappa += d0 == 0.0 && d2 == 0.0 ? hold_shift(shift, v0) : shift;
  start[i] = StartClass::clamped;
  return ends_at_once;
}

// Fires the witnesses of this pass that leave their state at once (pre: `immediate` from
// classify_start_witnesses), one change per element. Post: config is the configuration they lead to.
void ExactRun::fire_immediate() {
  Configuration& next = next_config;
  next = config;  // copied into storage reused from segment to segment
  for (const std::size_t i : immediate) {
    const auto e = static_cast<std::size_t>(wits[i].element);
    // One change per element per pass: its other witness is of the state it leaves.
    if (wits[i].kind == WitnessKind::piece ? next.state[e] != config.state[e] : next.friction[e] != config.friction[e])
      continue;
    fire_witness(wits[i], config, next);
    count_change();
  }
  config = next;
}

// The scan of the segment that starts at t (pre: start_segment), up to t_stop: the certified search of
// every witness, interval by interval. Returns the first crossing (local time and witness), none if the
// segment reaches t_stop; post: s0 holds the right end of the last interval, b its left end, root_pt the
// search's point at the crossing when have_root_pt. The observers see each interval that holds no crossing.
//
// Scan interval: a quarter period of the fastest mode, doubled while whole intervals are certified
// root-free at once, without a cap (a quiet span, where the bounds decide at once, costs a number of
// intervals logarithmic in its length), halved again (not below the quarter period) when one is not. Only
// the cost depends on it; the scan is certified for any length. A fixed scan_step is used as given, and a
// segment that would exceed the cap at it is refused before the work.
std::optional<ExactRun::Crossing> ExactRun::scan(const Segment& seg, double t_stop) {
  const double tau_stop = t_stop - t;
  const SpectralPropagator& p = *seg.propagator;
  const double H0 = opt.scan_step_s > 0.0 ? opt.scan_step_s
                    : p.max_rate() > 0.0 ? 0.5 * std::numbers::pi / p.max_rate()
                                         : tau_stop;
  const double Hmax = opt.scan_step_s > 0.0 ? opt.scan_step_s : std::max(H0, tau_stop);
  if (opt.scan_step_s > 0.0 && tau_stop / Hmax > static_cast<double>(scan_budget))
    throw NumericalError("scan limit: " + number_text(t_stop - t) + " s at scan intervals of " + number_text(Hmax) +
                         " s (fastest mode " + number_text(p.max_rate() / (2.0 * std::numbers::pi)) +
                         " Hz) would need more than the " + std::to_string(opt.max_scan_intervals) +
                         " scan intervals allowed (max_scan_intervals)");
  double H = H0;
  Sample& a = s0;  // the scan's left end, then each interval's right end in turn (storage reused)
  std::optional<Crossing> first;
  have_root_pt = false;
  while (a.tau < tau_stop && !first) {
    const double tb = std::min(a.tau + H, tau_stop);
    if (!(tb > a.tau))
      throw NumericalError("scan cannot advance at t = " + number_text(t + a.tau) + " s (interval " + number_text(H) +
                           " s is below the time resolution)");
    if (scan_budget == 0)
      throw NumericalError("scan limit: more than " + std::to_string(opt.max_scan_intervals) +
                           " scan intervals (max_scan_intervals) before t = " + number_text(t + a.tau) + " s");
    --scan_budget;
    loc.step(a, H, tb, b);  // the witnesses' kernels need only the exponentials: stepped from a's
    ++summary.scan_intervals;
    bool all_at_once = true;
    for (std::size_t i = 0; i < wits.size(); ++i) {
      auto r = loc.find_first(wits[i], a, b);
      all_at_once = all_at_once && loc.last_excluded_at_once();
      if (r && (!first || *r < first->tau)) {
        first = Crossing{*r, i};
        // The root search's point there, if it evaluated one: the segment's end reads it below.
        const ModalPoint* rp = loc.root_point(*r);
        have_root_pt = rp != nullptr;
        if (rp) root_pt = *rp;
      }
    }
    // An interval with the crossing goes to the observers at the segment's end, up to the crossing. They
    // do not touch H, so the scan, and every event, is the same whatever they do.
    if (!first) notify([&](SegmentObserver& o) { o.on_interval({a, b, loc}); });
    H = all_at_once ? std::min(2.0 * H, Hmax) : std::max(0.5 * H, H0);
    std::swap(a, b);
  }
  return first;
}

// End of the segment (pre: scan returned `crossing`): its end time and the state x there, checked finite
// and resolvable; the segment is stored and t advanced to its end. Post: t, x at the segment's end.
void ExactRun::end_segment(Segment& seg, const std::optional<Crossing>& crossing, double t_stop) {
  const SpectralPropagator& p = *seg.propagator;
  const double tau_end = crossing ? crossing->tau : t_stop - t;
  // A segment that reaches its breakpoint ends on it exactly (t + (t_stop - t) may round below it).
  seg.t_end_s = crossing ? std::min(t + tau_end, t_stop) : t_stop;
  if (crossing && have_root_pt && root_pt.tau == tau_end) std::swap(end_pt, root_pt);
  else p.exponentials(seg.coeffs, tau_end, end_pt);
  if (crossing && !observers.empty()) {
    // The last interval, from its left end (b, after the scan's swap) to the crossing.
    interval_end.tau = tau_end;
    interval_end.pt = end_pt;
    interval_end.memo_size = 0;
    interval_end.step_h = 0.0;
    notify([&](SegmentObserver& o) { o.on_interval({b, interval_end, loc}); });
  }
  p.evaluate(seg.coeffs, end_pt, end_c, end_cd);
  p.reconstruct(end_c, x);
  x.tail(n) *= w0;
  if (!x.allFinite()) throw NumericalError("non-finite state at t = " + number_text(seg.t_end_s));
  if (!(x.head(n).cwiseAbs().maxCoeff() <= max_angle))
    throw NumericalError("angles reach " + number_text(x.head(n).cwiseAbs().maxCoeff()) + " rad at t = " +
                         number_text(seg.t_end_s) + " s, beyond " + number_text(max_angle) +
                         " rad, where double precision can no longer resolve the clearance");
  notify([&](SegmentObserver& o) { o.on_segment_end({seg, x, crossing.has_value()}); });
  segments.push_back(std::move(seg));
  t = segments.back().t_end_s;
  if (segments.back().t_begin_s != t) instant_friction = config.friction;  // a new instant
}

// Fire at the crossing that ended the last segment (pre: end_segment, t at the crossing): config takes the
// crossed witness's new state, and the boundary counts as crossed at this instant for the next start.
void ExactRun::fire_crossing(const Crossing& crossing) {
  next_config = config;
  fire_witness(wits[crossing.witness], config, next_config);
  std::swap(config, next_config);
  count_change();
  if (segments.back().t_begin_s == t) count_pass();  // a segment that ended where it began: one more pass at t
}

// Summary (pre: t reached the end time): the Solution, with this run's counters (the observers' work on
// the locator excluded).
Solution ExactRun::summarize() {
  summary.segments = segments.size();
  summary.max_scan_intervals = opt.max_scan_intervals;
  summary.events = events.size();
  summary.configurations = workspace->decompositions() - decomp0;
  summary.cache_hits = workspace->hits() - hits0;
  summary.cache_evictions = workspace->evictions() - evict0;
  summary.decomposition_bytes = workspace->decomposition_bytes();
  summary.peak_decomposition_bytes = workspace->peak_decomposition_bytes();
  std::vector<const SpectralPropagator*> held;
  held.reserve(segments.size());
  for (const Segment& sg : segments) held.push_back(sg.propagator.get());
  std::sort(held.begin(), held.end());
  summary.solution_decomposition_bytes = static_cast<std::size_t>(std::unique(held.begin(), held.end()) - held.begin()) *
                                         SpectralPropagator::memory_bytes(model);
  summary.evaluations = loc.evaluations() - eval0 - observer_evaluations;
  summary.root_iterations = loc.root_iterations() - iter0 - observer_iterations;
  summary.unresolved_tangencies = loc.unresolved() - unresolved0 - observer_unresolved;
  summary.termination = Termination::reached_end_time;
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return Solution(std::move(model_ptr), std::move(segments), std::move(events), std::move(summary));
}

// Calls each observer, its work on the locator kept out of the run's counters.
template <class F>
void ExactRun::notify(F&& call) {
  if (observers.empty()) return;
  const std::size_t e0 = loc.evaluations(), i0 = loc.root_iterations(), u0 = loc.unresolved();
  for (SegmentObserver* o : observers) call(*o);
  observer_evaluations += loc.evaluations() - e0;
  observer_iterations += loc.root_iterations() - i0;
  observer_unresolved += loc.unresolved() - u0;
}

// Fires witness w (fire) and shows the change to the observers: the event it recorded, if it recorded one.
void ExactRun::fire_witness(const Witness& w, const Configuration& before, Configuration& next) {
  const std::size_t count = events.size();
  const std::int8_t from = w.kind == WitnessKind::piece ? before.state[static_cast<std::size_t>(w.element)]
                                                        : Model::friction_state(before, w.element);
  fire(w, t, before, next, events, crossed);
  if (observers.empty()) return;
  Event* recorded = events.size() > count ? &events.back() : nullptr;
  notify([&](SegmentObserver& o) {
    o.on_event({t, w.element, w.kind != WitnessKind::piece, w.boundary, from, w.to, before, next, x, recorded});
  });
}

bool ExactRun::on_boundary(const Witness& w) const {
  return std::find(crossed.begin(), crossed.end(), std::make_pair(w.element, w.boundary)) != crossed.end();
}

bool ExactRun::broke_away(int e) const {
  return std::find(crossed.begin(), crossed.end(), std::make_pair(e, kBreakPositive)) != crossed.end() ||
         std::find(crossed.begin(), crossed.end(), std::make_pair(e, kBreakNegative)) != crossed.end();
}

// 64 eps times the terms of element e's twist acceleration: the rounding of its input part.
double ExactRun::input_rounding(int e) const {
  double sum = 0.0;
  for (const TwistTerm& g : model.terms(e)) sum += std::abs(g.gain) * accel_scale(g.inertia);
  return 64.0 * std::numeric_limits<double>::epsilon() * sum;
}

void ExactRun::count_change() {
  if (++changes > opt.max_events)
    throw NumericalError("event storm: more than " + std::to_string(opt.max_events) +
                         " contact changes (events, and those undone at their instant) before t = " + number_text(t) + " s");
}

void ExactRun::count_pass() {
  if (++instant_passes >= opt.max_events_per_instant)
    throw NumericalError("event storm: more than " + std::to_string(opt.max_events_per_instant) +
                         " contact changes at t = " + number_text(t) + " s");
}

// The segment that starts at t in the configuration of its propagator (already in sg.propagator): its
// coefficients, its witnesses (wits) and their kernels (unless prepare_kernels is false: enough to classify
// them), the sample s0 of its start and the input's rounding scale (accel_scale).
void ExactRun::begin_segment(Segment& sg, bool prepare_kernels) {
  const SpectralPropagator& p = *sg.propagator;
  sg.t_begin_s = t;
  excitation.affine_on_piece(piece_start, t, sg.u0_N_m, sg.u1_N_m_s);
  scaled = x;
  scaled.tail(n) /= w0;
  p.project_state(scaled, sg.coeffs.c0, residual);
  if (p.n_frozen() > 0)  // stuck: the stuck twists' spring torques are part of the constant input
    accel = Jinv.cwiseProduct(sg.u0_N_m + p.offsets() + p.frozen_torque(sg.coeffs.c0));
  else
    accel = Jinv.cwiseProduct(sg.u0_N_m + p.offsets());
  p.project_accel(accel, sg.coeffs.b0);
  // The accelerations' rounding scale per inertia (classify_start's input_rounding).
  accel_scale = sg.u0_N_m.cwiseAbs() + p.offsets().cwiseAbs();
  if (p.n_frozen() > 0) accel_scale += p.frozen_torque(sg.coeffs.c0).cwiseAbs();
  accel_scale = accel_scale.cwiseProduct(Jinv);
  // A constant torque (the common case): its slope projects to zero exactly, without the product.
  if (sg.u1_N_m_s.isZero(0.0)) {
    sg.coeffs.b1.setZero(p.n_state());
  } else {
    accel = Jinv.cwiseProduct(sg.u1_N_m_s);
    p.project_accel(accel, sg.coeffs.b1);
  }
  if (!sg.coeffs.c0.allFinite() || !sg.coeffs.b0.allFinite() || !sg.coeffs.b1.allFinite())
    throw NumericalError("non-finite state or input at t = " + number_text(t));
  wits = witnesses_for(model, p, sg.u0_N_m, sg.u1_N_m_s, wit_pool);
  loc.bind(&p, &sg.coeffs, tol, t);
  // An element's witnesses watch one row (witnesses_for): the first one's kernel serves the others.
  for (std::size_t i = 0; prepare_kernels && i < wits.size(); ++i) {
    const bool same_row = i > 0 && wits[i].kind == WitnessKind::piece && wits[i - 1].kind == WitnessKind::piece &&
                          wits[i].element == wits[i - 1].element;
    if (same_row) loc.share_kernel(wits[i - 1], wits[i]);
    else loc.prepare(wits[i]);
  }
  loc.sample(0.0, s0);
}

// Whether element e changed its friction state at this instant.
bool ExactRun::friction_changed_now(int e) const {
  return std::any_of(crossed.begin(), crossed.end(), [&](const std::pair<int, int>& c) {
    return c.first == e && (c.second == kSlipEnd || c.second == kBreakPositive || c.second == kBreakNegative);
  });
}

// Whether two or more friction elements changed at this instant.
bool ExactRun::several_friction_changes() const {
  return std::count_if(model.friction_elements().begin(), model.friction_elements().end(),
                       [&](int e) { return friction_changed_now(e); }) >= 2;
}

// Each friction element's events of this instant become one, its net change (none if it has none), at
// the place of its first; the others keep their order.
void ExactRun::merge_instant_friction_events() {
  std::size_t i0 = events.size();
  while (i0 > 0 && events[i0 - 1].t_s == t) --i0;
  std::size_t out = i0;
  for (std::size_t i = i0; i < events.size(); ++i) {
    const Event& ev = events[i];
    const auto first = std::find_if(events.begin() + static_cast<std::ptrdiff_t>(i0), events.begin() + static_cast<std::ptrdiff_t>(out),
                                    [&](const Event& k) { return ev.friction && k.friction && k.element == ev.element; });
    if (first != events.begin() + static_cast<std::ptrdiff_t>(out)) {
      first->to = ev.to;
      continue;
    }
    events[out++] = ev;
  }
  events.resize(out);
  std::erase_if(events, [](const Event& ev) { return ev.friction && ev.from == ev.to; });
}

bool ExactRun::at_zero_rate(int e) const { return std::find(zero_rate.begin(), zero_rate.end(), e) != zero_rate.end(); }

// The first element at zero rate (element order) whose friction state does not hold in configuration c
// at t, and the state it goes to: a stuck one whose torque leaves [-T_f, T_f] (its breakaway witness
// heads out: to that slip), a slipping one whose rate heads back through zero (to stick). Classified as
// every segment start is; none: every stuck element's constraint torque holds and every slipping one
// slips in the sign of its torque.
std::optional<std::pair<int, std::int8_t>> ExactRun::first_inconsistent(const Configuration& c, Segment& sg) {
  sg.propagator = workspace->propagator(c, opt.max_decomposition_bytes);
  const SpectralPropagator& p = *sg.propagator;
  begin_segment(sg, false);
  for (const Witness& w : wits) {
    if (w.kind == WitnessKind::piece || !at_zero_rate(w.element)) continue;
    Witness probe = w;
    const bool slipping = w.kind == WitnessKind::slip_end;
    if (classify_start(probe, s0, p, tol, slipping, 2 * n + 2, input_rounding(w.element)) == StartClass::immediate)
      return std::pair<int, std::int8_t>{w.element, slipping ? kStick : w.to};
  }
  return std::nullopt;
}

// Resolves every friction element at zero rate together (doc/design.md, "Friction at one instant"): the
// friction states in which all of them hold, fewest changes from the states before the instant first.
// Records each element's net change once, in place of its changes at this instant so far. False if none
// holds (config is then as it was).
bool ExactRun::resolve_friction(Segment& sg) {
  zero_rate.clear();
  for (int e : model.friction_elements())
    if (Model::friction_state(config, e) == kStick || friction_changed_now(e)) zero_rate.push_back(e);
  Configuration c = config;
  if (!find_consistent_friction(c, sg)) return false;
  record_net_friction_changes(c);
  config = c;
  return true;
}

// The search of resolve_friction, in c (config's friction states at entry): enumerated up to
// kMaxEnumerated elements at zero rate, by the number of changes; beyond, single changes by the
// least-index rule. True with c's friction states holding, false if none was found.
bool ExactRun::find_consistent_friction(Configuration& c, Segment& sg) {
  const std::size_t m = zero_rate.size();
  bool found = false;
  if (m <= kMaxEnumerated) {
    std::size_t total = 1;
    for (std::size_t j = 0; j < m; ++j) total *= 3;
    for (std::size_t d = 0; d <= m && !found; ++d)
      for (std::size_t code = 0; code < total && !found; ++code) {
        std::size_t k = code, changed = 0;
        for (std::size_t j = 0; j < m; ++j, k /= 3) {
          const auto e = static_cast<std::size_t>(zero_rate[j]);
          c.friction[e] = other_friction_state(instant_friction[e], static_cast<int>(k % 3));
          changed += k % 3 != 0;
        }
        found = changed == d && !first_inconsistent(c, sg);
      }
  } else {
    for (std::size_t pivot = 0; pivot <= kMaxPivotsPerElement * m && !found; ++pivot) {
      const auto bad = first_inconsistent(c, sg);
      if (bad) c.friction[static_cast<std::size_t>(bad->first)] = bad->second;
      found = !bad;
    }
  }
  return found;
}

// Each element's first event of this instant becomes its net change to c (or goes, if it has none), its
// later ones go; an element without an event here whose state changed gets one at the end. The boundaries
// crossed at the instant become those of c's slips.
void ExactRun::record_net_friction_changes(const Configuration& c) {
  std::size_t i0 = events.size();
  while (i0 > 0 && events[i0 - 1].t_s == t) --i0;
  std::vector<int> recorded;
  std::size_t out = i0;
  for (std::size_t i = i0; i < events.size(); ++i) {
    Event ev = events[i];
    if (ev.friction && at_zero_rate(ev.element)) {
      const auto e = static_cast<std::size_t>(ev.element);
      const bool first_here = std::find(recorded.begin(), recorded.end(), ev.element) == recorded.end();
      if (first_here) recorded.push_back(ev.element);
      if (!first_here || c.friction[e] == instant_friction[e]) continue;
      ev.from = instant_friction[e];
      ev.to = c.friction[e];
    }
    events[out++] = ev;
  }
  events.resize(out);
  std::erase_if(crossed, [&](const std::pair<int, int>& cb) { return at_zero_rate(cb.first) && cb.second < 0; });
  for (int e : zero_rate) {
    const auto i = static_cast<std::size_t>(e);
    if (c.friction[i] != instant_friction[i] && std::find(recorded.begin(), recorded.end(), e) == recorded.end()) {
      events.push_back({t, e, instant_friction[i], c.friction[i], true});
      count_change();
    }
    // A slip that starts at this instant starts from zero rate, as after a breakaway.
    if (c.friction[i] != kStick) {
      crossed.emplace_back(e, c.friction[i] > 0 ? kBreakPositive : kBreakNegative);
      crossed.emplace_back(e, kSlipEnd);
    }
  }
}

}  // namespace

Solution simulate(const Model& model, const Excitation& excitation, const InitialState& initial,
                  const SimulationOptions& options, Workspace* workspace) {
  return simulate(std::make_shared<const Model>(model), excitation, initial, options, workspace);
}

Solution simulate(std::shared_ptr<const Model> model_ptr, const Excitation& excitation, const InitialState& initial,
                  const SimulationOptions& opt, Workspace* workspace) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Model& model = *model_ptr;
  check_arguments(model, excitation, initial, opt);
  std::unique_ptr<Workspace> own;
  if (!workspace) {
    own = std::make_unique<Workspace>(model);
    workspace = own.get();
  }
  Configuration config = initial_configuration(model, initial);
  // The gap-depth measurement that visit_depth_element asks for: an observer of the run, before the caller's.
  std::optional<VisitDepthObserver> depth;
  std::vector<SegmentObserver*> observers;
  if (opt.visit_depth_element >= 0) observers.push_back(&depth.emplace(model, opt.visit_depth_element));
  for (SegmentObserver* o : opt.observers)
    if (o) observers.push_back(o);
  return ExactRun(std::move(model_ptr), excitation, initial, std::move(config), opt, *workspace, std::move(observers), wall0)
      .run();
}

}  // namespace clunk
