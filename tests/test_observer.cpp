// SegmentObserver: an observer of the exact solver sees each segment, each scan span and each contact change
// of the run, in order, and the run is the same with it as without.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solver/event_locator.hpp"
#include "clunk/solver/segment_observer.hpp"

using namespace clunk;

namespace {

struct Recorder final : SegmentObserver {
  struct Start {
    double t_begin, t_stop;
    std::uint64_t key;
  };
  struct End {
    double t_begin, t_end;
    bool at_crossing;
    Eigen::VectorXd x;
  };
  struct Change {
    Event event;
    bool recorded, before_ok, after_ok;
    Eigen::VectorXd x;
  };
  const Model* model = nullptr;
  std::vector<Start> starts;
  std::vector<End> ends;
  std::vector<Change> changes;
  std::vector<std::vector<std::pair<double, double>>> spans;  // per segment, [lo.tau, hi.tau]

  void on_segment_start(const SegmentStartView& v) override {
    starts.push_back({v.segment.t_begin_s, v.t_stop_s, model->key(v.config)});
    spans.emplace_back();
  }
  void on_interval(const ScanIntervalView& v) override { spans.back().emplace_back(v.lo.tau, v.hi.tau); }
  void on_segment_end(const SegmentEndView& v) override {
    ends.push_back({v.segment.t_begin_s, v.segment.t_end_s, v.at_crossing, v.x});
  }
  void on_event(const EventView& v) override {
    const auto i = static_cast<std::size_t>(v.element);
    changes.push_back({Event{v.t_s, v.element, v.from, v.to, v.friction}, v.recorded != nullptr,
                       v.before.state[i] == v.from, v.after.state[i] == v.to, v.x});
  }
};

}  // namespace

TEST_CASE("an observer sees every segment, scan span and contact change of the run, which it leaves as it is") {
  const Scene sc = paper_scene();
  SimulationOptions plain = simulation_options(sc);
  Recorder rec;
  rec.model = sc.model.get();
  SimulationOptions observed = plain;
  observed.observers = {&rec, nullptr};
  const Solution a = simulate(sc.model, sc.excitation, sc.initial_state(), plain);
  const Solution b = simulate(sc.model, sc.excitation, sc.initial_state(), observed);

  // The same run, bit for bit, and the same counters.
  REQUIRE(a.segments().size() == b.segments().size());
  for (std::size_t i = 0; i < a.segments().size(); ++i) {
    CHECK(a.segments()[i].t_begin_s == b.segments()[i].t_begin_s);
    CHECK(a.segments()[i].t_end_s == b.segments()[i].t_end_s);
  }
  REQUIRE(a.events().size() == b.events().size());
  CHECK(a.summary().evaluations == b.summary().evaluations);
  CHECK(a.summary().scan_intervals == b.summary().scan_intervals);

  // One start and one end per segment, in order, each with the segment's configuration and times.
  const auto& segs = b.segments();
  REQUIRE(rec.starts.size() == segs.size());
  REQUIRE(rec.ends.size() == segs.size());
  REQUIRE(segs.size() > 10);  // the paper's rattle
  std::size_t crossings = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    CHECK(rec.starts[i].t_begin == segs[i].t_begin_s);
    CHECK(rec.starts[i].key == sc.model->key(segs[i].propagator->config()));
    CHECK(rec.starts[i].t_stop >= segs[i].t_end_s);
    CHECK(rec.ends[i].t_end == segs[i].t_end_s);
    crossings += rec.ends[i].at_crossing;
    // The end state is the segment's own closed form at its end (the left limit).
    const State left = b.state_left(segs[i].t_end_s);
    const Eigen::Index n = left.theta_rad.size();
    CHECK((rec.ends[i].x.head(n) - left.theta_rad).cwiseAbs().maxCoeff() <= 1e-12);
    CHECK((rec.ends[i].x.tail(n) - left.omega_rad_s).cwiseAbs().maxCoeff() <= 1e-9);
    // The spans without a crossing cover the segment from its start to its end, end to end.
    const auto& sp = rec.spans[i];
    REQUIRE(!sp.empty());
    CHECK(sp.front().first == 0.0);
    for (std::size_t k = 1; k < sp.size(); ++k) CHECK(sp[k].first == sp[k - 1].second);
    const double duration = segs[i].t_end_s - segs[i].t_begin_s;
    CHECK(std::abs(sp.back().second - duration) <= 4.0 * std::numeric_limits<double>::epsilon() * segs[i].t_end_s);
  }

  // Every contact change, as recorded in the Solution, with its states before and after; one crossing ends a
  // segment for each change that is not at a segment's start instant.
  REQUIRE(rec.changes.size() == b.events().size());
  for (std::size_t k = 0; k < rec.changes.size(); ++k) {
    const Event& ev = b.events()[k];
    const Recorder::Change& c = rec.changes[k];
    CHECK(c.recorded);
    CHECK(c.before_ok);
    CHECK(c.after_ok);
    CHECK(c.event.t_s == ev.t_s);
    CHECK(c.event.element == ev.element);
    CHECK(c.event.from == ev.from);
    CHECK(c.event.to == ev.to);
  }
  CHECK(crossings == b.events().size());  // the paper's rattle has no change at a segment's start instant
  // At a crossing the state passed to on_event is the end state of the segment it ends.
  std::size_t k = 0;
  for (const Recorder::End& e : rec.ends)
    if (e.at_crossing) CHECK(rec.changes[k++].x == e.x);
}

TEST_CASE("a run says why it ended: it reached its end time, in the words of the outputs") {
  const Solution s = simulate(paper_scene());
  CHECK(s.summary().termination == Termination::reached_end_time);
  CHECK(std::string(to_string(s.summary().termination)) == "reached end time");
}
