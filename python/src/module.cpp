// clunk._clunk: the native half of the Python module `clunk` (pybind11). The Python half (python/clunk/)
// builds designs, DataFrames and the Dask path on top of these functions.
//
// Every function that runs native work releases the GIL while it does; Python objects are built after it is
// taken back. clunk::InputError becomes clunk.InputError (a ValueError), clunk::NumericalError becomes
// clunk.NumericalError (a RuntimeError), each with the library's message (the CLI prints the same text after
// "clunk: ").
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "clunk/analysis.hpp"
#include "clunk/simulation.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"
#include "clunk/sweeps/sweep.hpp"

namespace py = pybind11;

namespace {

using Assignments = std::vector<clunk::ParameterAssignment>;

/// A scene together with what rebuilds it anywhere: the TOML text it was parsed from, its source name, and
/// each with_parameters step applied since. Pickled as that triple, so a Dask worker rebuilds exactly the
/// same scene (the same parser and the same assignments, in the same order).
struct PyScene {
  std::string text, source;
  std::vector<Assignments> steps;
  std::shared_ptr<const clunk::Scene> scene;
};

PyScene make_scene(std::string text, std::string source, std::vector<Assignments> steps) {
  PyScene s{std::move(text), std::move(source), std::move(steps), nullptr};
  py::gil_scoped_release release;
  clunk::Scene sc = clunk::parse_scene(s.text, s.source);
  for (const Assignments& a : s.steps) sc = clunk::with_parameters(sc, a);
  s.scene = std::make_shared<const clunk::Scene>(std::move(sc));
  return s;
}

std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw clunk::InputError(path, "file", "cannot be opened");
  std::string text;
  char buf[65536];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw clunk::InputError(path, "file", "cannot be read");
  return text;
}

/// One assignment: a str path and a real number (an int, a float, a numpy scalar; not a str), or a str for
/// a name path (metrics.element, metrics.body). TypeError naming the path otherwise.
clunk::ParameterAssignment assignment_of(const py::handle& path, const py::handle& value) {
  if (!py::isinstance<py::str>(path))
    throw py::type_error("with_parameters: a parameter path is a str, got " + std::string(py::str(py::type::of(path).attr("__name__"))));
  const std::string p = path.cast<std::string>();
  if (clunk::is_name_parameter_path(p)) {
    if (!py::isinstance<py::str>(value))
      throw py::type_error("with_parameters: the value of '" + p + "' must be a name (str), got " +
                           std::string(py::str(py::type::of(value).attr("__name__"))) + " " + std::string(py::repr(value)));
    return {p, value.cast<std::string>()};
  }
  const auto refuse = [&] {
    return py::type_error("with_parameters: the value of '" + p + "' must be a real number, got " +
                          std::string(py::str(py::type::of(value).attr("__name__"))) + " " + std::string(py::repr(value)));
  };
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value) || !PyNumber_Check(value.ptr())) throw refuse();
  try {
    return {p, value.cast<double>()};
  } catch (const py::cast_error&) {
    throw refuse();
  }
}

Assignments assignments_of(const py::object& values) {
  Assignments out;
  if (py::isinstance<py::dict>(values)) {
    for (auto item : values.cast<py::dict>()) out.push_back(assignment_of(item.first, item.second));
  } else {
    for (auto item : values) {
      if (!py::isinstance<py::tuple>(item) && !py::isinstance<py::list>(item))
        throw py::type_error("with_parameters: an assignment is a (path, value) pair");
      auto pair = py::reinterpret_borrow<py::sequence>(item);
      if (pair.size() != 2) throw py::value_error("an assignment is a (path, value) pair");
      out.push_back(assignment_of(py::object(pair[0]), py::object(pair[1])));
    }
  }
  return out;
}

/// The metric settings a scene asks for, as `clunk map` takes them: the [metrics] element (else the first
/// clearance), body (else the element's `to` inertia, its `from` when `to` is ground), window and min_depth.
struct CaseSettings {
  clunk::ImpactOptions impacts;
  clunk::MetricOptions metrics;
  clunk::SimulationOptions simulation;
};

CaseSettings settings_of(const clunk::Scene& sc, const std::string& element, const std::string& body) {
  const clunk::Model& m = *sc.model;
  CaseSettings s;
  if (!element.empty()) {
    auto e = m.find_element(element);
    if (!e) throw clunk::InputError("element", element, "names no element of the scene");
    if (!m.element(*e).has_clearance()) throw clunk::InputError("element", element, "has no clearance");
    s.impacts.element = *e;
  } else {
    s.impacts.element = clunk::metric_element(sc);
  }
  clunk::AnalysisOverrides ao;
  ao.element = s.impacts.element;
  if (!body.empty()) {
    auto b = m.find_inertia(body);
    if (!b) throw clunk::InputError("body", body, "names no inertia of the scene");
    ao.body = *b;
  }
  const clunk::AnalysisOptions an = clunk::analysis_options(sc, ao);
  s.impacts = an.impacts;
  s.metrics = an.metrics;
  std::string err;
  if (!s.metrics.window.IsValid(&err)) throw clunk::InputError(sc.source, "metrics.tw1/tw2", err);
  s.simulation = clunk::simulation_options(sc);
  return s;
}

struct PySolution {
  std::shared_ptr<const clunk::Scene> scene;
  std::shared_ptr<const clunk::Solution> solution;
};

PySolution run_simulate(const PyScene& s, std::optional<double> t_end, std::optional<std::size_t> max_scan_intervals,
                        std::optional<std::size_t> max_decomposition_bytes) {
  clunk::SimulationOverrides ov;  // the CLI's --t-end, --max-scan-intervals, --max-decomposition-bytes
  ov.t_end_s = t_end;
  ov.max_scan_intervals = max_scan_intervals;
  ov.max_decomposition_bytes = max_decomposition_bytes;
  py::gil_scoped_release release;
  // the scene-level run (clunk/simulation.hpp): the options every command takes from a scene
  auto sol = std::make_shared<const clunk::Solution>(clunk::simulate(*s.scene, ov));
  return {s.scene, std::move(sol)};
}

struct EventRecord {
  double t_s;
  std::int32_t element;
  std::int8_t from;
  std::int8_t to;
  bool friction;  ///< from/to are friction states (-1 slip-, 0 stick, +1 slip+)
};

// fields(x, "key", &T::member, ...): a dict of named members of x.
template <class T>
void put_fields(py::dict&, const T&) {}
template <class T, class M, class... Rest>
void put_fields(py::dict& d, const T& x, const char* key, M T::*member, Rest... rest) {
  d[key] = x.*member;
  put_fields(d, x, rest...);
}
template <class T, class... Rest>
py::dict fields(const T& x, Rest... rest) {
  py::dict d;
  put_fields(d, x, rest...);
  return d;
}

/// The `summary` object of `clunk simulate --json`.
py::dict summary_dict(const clunk::SolverSummary& s) {
  using S = clunk::SolverSummary;
  py::dict d;  // in the order of the JSON: solver, termination, then the counters
  d["solver"] = s.solver;
  d["termination"] = clunk::to_string(s.termination);
  const py::dict counters = fields(s, "segments", &S::segments, "events", &S::events,
                "configurations", &S::configurations, "cache_hits", &S::cache_hits, "cache_evictions",
                &S::cache_evictions, "decomposition_bytes", &S::decomposition_bytes, "peak_decomposition_bytes",
                &S::peak_decomposition_bytes, "solution_decomposition_bytes", &S::solution_decomposition_bytes, "evaluations",
                &S::evaluations, "root_iterations",
                &S::root_iterations, "scan_intervals", &S::scan_intervals, "max_condition", &S::max_condition,
                "wall_time_s", &S::wall_time_s);
  for (const auto& [key, value] : counters) d[key] = value;
  return d;
}

/// The metrics of a labelled impact as `clunk map --json` has them.
py::dict metrics_dict(const clunk::ImpactMetrics& m) {
  using M = clunk::ImpactMetrics;
  return fields(m, "Q2_J", &M::Q2, "Q3_rad_s2", &M::Q3, "Q4_rad_s", &M::Q4, "Q5_N_m", &M::Q5, "Q6_rad_s2", &M::Q6,
                "Q7_rad2_s4", &M::Q7, "Q7star_rad_s2", &M::Q7star, "t_peak_Q4_s", &M::t_peak_Q4_s, "t_peak_Q5_s",
                &M::t_peak_Q5_s, "interrupted_Q4",
                &M::interrupted_Q4, "interrupted_Q5", &M::interrupted_Q5, "interrupted_Q6", &M::interrupted_Q6);
}

py::object optional_float(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::dict impacts_dict(const clunk::ImpactAnalysis& a, const std::map<std::string, clunk::ImpactMetrics>* metrics) {
  py::dict d;
  d["Q1"] = a.Q1;
  d["primaries"] = a.primaries;
  d["secondaries"] = a.secondaries;
  d["single_sided"] = a.single_sided;
  d["t_c_s"] = optional_float(a.t_c_s);
  d["t_f_s"] = optional_float(a.t_f_s);
  py::list list;
  for (const clunk::Impact& im : a.impacts) {
    py::dict i;
    i["t_s"] = im.t_s;
    i["t_entry_s"] = im.t_entry_s;
    i["side"] = static_cast<int>(im.side);
    i["kind"] = clunk::to_string(im.kind);
    i["depth_fraction"] = im.depth_fraction;
    i["label"] = im.label;
    if (metrics && !im.label.empty()) i.attr("update")(metrics_dict(metrics->at(im.label)));
    list.append(i);
  }
  d["impacts"] = list;
  return d;
}

/// A Design of the C++ sweep from the paths and a 2-d array of values (row i: the value of each path).
clunk::Design design_of(const std::vector<std::string>& paths,
                        const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
  if (values.ndim() != 2 || static_cast<std::size_t>(values.shape(1)) != paths.size())
    throw py::value_error("values must be a 2-d array with one column per path");
  clunk::Design d;
  d.paths = paths;
  auto v = values.unchecked<2>();
  d.cases.assign(static_cast<std::size_t>(values.shape(0)), std::vector<double>(paths.size()));
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    for (py::ssize_t p = 0; p < v.shape(1); ++p) d.cases[static_cast<std::size_t>(i)][static_cast<std::size_t>(p)] = v(i, p);
  return d;
}

const char* type_name(clunk::ColumnType t) {
  switch (t) {
    case clunk::ColumnType::integer: return "integer";
    case clunk::ColumnType::real: return "real";
    case clunk::ColumnType::text: return "text";
  }
  return "real";
}

/// The table's columns, in order, as a list of (name, type, values, missing): integer columns an int64
/// array, real ones a float64 array (NaN where missing), text ones a list of str (None where missing), and
/// `missing` a bool array. Missing as the table formats have it: a non-finite real and an empty text too.
/// `first` is added to the `case` column (a block of cases of a larger design).
py::list table_columns(const clunk::SweepTable& t, std::int64_t first) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto n = static_cast<py::ssize_t>(t.rows.size());
  py::list out;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const clunk::ColumnType type = t.columns[c].type;
    py::array_t<bool> missing(n);
    py::object values;
    if (type == clunk::ColumnType::text) {
      py::list l;
      for (py::ssize_t i = 0; i < n; ++i) {
        const auto* s = std::get_if<std::string>(&t.rows[static_cast<std::size_t>(i)][c]);
        missing.mutable_at(i) = !s || s->empty();
        l.append(missing.at(i) ? py::object(py::none()) : py::object(py::str(*s)));
      }
      values = std::move(l);
    } else if (type == clunk::ColumnType::integer) {
      py::array_t<std::int64_t> a(n);
      for (py::ssize_t i = 0; i < n; ++i) {
        const auto* v = std::get_if<std::int64_t>(&t.rows[static_cast<std::size_t>(i)][c]);
        missing.mutable_at(i) = !v;
        a.mutable_at(i) = v ? *v + (c == 0 ? first : 0) : 0;
      }
      values = std::move(a);
    } else {
      py::array_t<double> a(n);
      for (py::ssize_t i = 0; i < n; ++i) {
        const auto* v = std::get_if<double>(&t.rows[static_cast<std::size_t>(i)][c]);
        missing.mutable_at(i) = !v || !std::isfinite(*v);
        a.mutable_at(i) = missing.at(i) ? nan : *v;
      }
      values = std::move(a);
    }
    out.append(py::make_tuple(t.columns[c].name, type_name(type), values, missing));
  }
  return out;
}

/// The C++ sweep (lib/clunk/sweeps/sweep.hpp: run_sweep, one run_sweep_case per case) of the cases in
/// `values` on `threads` threads, the GIL released; `first` numbers them first, first + 1, ...
py::list run_sweep_block(const PyScene& s, const std::vector<std::string>& paths,
                         const py::array_t<double, py::array::c_style | py::array::forcecast>& values,
                         std::int64_t first, int threads) {
  if (threads < 1) throw clunk::InputError("sweep", "threads", "must be >= 1, got " + std::to_string(threads));
  if (first < 0) throw clunk::InputError("sweep", "first", "must be >= 0, got " + std::to_string(first));
  const clunk::Design d = design_of(paths, values);
  clunk::SweepOptions o;
  o.threads = threads;
  // Between cases, the calling thread (one of the sweep's workers, clunk::run_workers) looks for signals with
  // the GIL: a Ctrl-C then stops the sweep after the cases in progress and raises KeyboardInterrupt, rather
  // than when the whole sweep has ended. Python handles signals on its main thread only.
  struct Interrupted {};
  const std::thread::id caller = std::this_thread::get_id();
  bool interrupted = false;
  o.progress = [&](std::size_t, std::size_t) {
    if (std::this_thread::get_id() != caller) return;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // the handler's exception (KeyboardInterrupt) stays set, raised below
      interrupted = true;
      throw Interrupted{};
    }
  };
  clunk::SweepTable t;
  try {
    py::gil_scoped_release release;
    t = clunk::run_sweep(*s.scene, d, o);
  } catch (const Interrupted&) {
  }
  if (interrupted) throw py::error_already_set();
  return table_columns(t, first);
}

/// A table written by `clunk sweep --out` read by the C++ reader of `clunk sweep merge` (clunk::parse_table:
/// CSV, JSON lines, HDF5 where built; its identity checked): (columns as table_columns, provenance JSON text).
py::tuple read_table_columns(const std::string& path) {
  const std::string format = clunk::format_from_extension(path);
  if (format.empty()) throw clunk::InputError(path, "format", "read_table reads .csv, .jsonl, .ndjson, .h5 and .hdf5");
  if (format == "hdf5" && !clunk::have_hdf5()) throw clunk::InputError(path, "format", "this build has no HDF5");
  clunk::SweepTable t;
  {
    py::gil_scoped_release release;
    t = clunk::parse_table(read_file(path), format, path);
  }
  return py::make_tuple(table_columns(t, 0), t.provenance);
}

py::dict modes_of(const PyScene& s, const std::vector<std::string>& open) {
  const clunk::Model& m = *s.scene->model;
  clunk::Configuration config = m.all_contact();
  for (const std::string& name : open) {
    auto e = m.find_element(name);
    if (!e) throw clunk::InputError("--open", name, "names no element of the scene");
    if (!m.element(*e).has_clearance()) throw clunk::InputError("--open", name, "has no clearance to open");
    config.state[static_cast<std::size_t>(*e)] = 0;
  }
  clunk::ModalAnalysis modes;
  {
    py::gil_scoped_release release;
    modes = clunk::analyse_modes(m, config);
  }
  const py::ssize_t ni = m.n_inertias();
  py::dict d;
  d["configuration"] = m.describe(config);
  py::list names;
  for (const clunk::Inertia& in : m.inertias()) names.append(in.name);
  d["inertias"] = names;
  py::array_t<double> hz(static_cast<py::ssize_t>(modes.undamped.size()));
  py::array_t<double> shapes({static_cast<py::ssize_t>(modes.undamped.size()), ni});
  for (std::size_t r = 0; r < modes.undamped.size(); ++r) {
    hz.mutable_at(static_cast<py::ssize_t>(r)) = modes.undamped[r].f_Hz;
    for (py::ssize_t i = 0; i < ni; ++i) shapes.mutable_at(static_cast<py::ssize_t>(r), i) = modes.undamped[r].shape(i);
  }
  d["undamped_f_Hz"] = hz;
  d["undamped_shapes"] = shapes;
  py::list damped;
  for (const clunk::DampedMode& dm : modes.damped) {
    py::dict x;
    x["f_n_Hz"] = dm.f_n_Hz;
    x["f_d_Hz"] = dm.f_d_Hz;
    x["zeta"] = dm.zeta;
    x["oscillatory"] = dm.oscillatory;
    x["lambda"] = dm.lambda;
    py::array_t<std::complex<double>> shape(ni);
    for (py::ssize_t i = 0; i < ni; ++i) shape.mutable_at(i) = dm.shape(i);
    x["shape"] = shape;
    damped.append(x);
  }
  d["damped"] = damped;
  return d;
}

py::dict run_map_of(const PyScene& s, std::optional<std::vector<double>> Tm, std::optional<std::vector<double>> ratios,
                    int threads) {
  const clunk::Scene& sc = *s.scene;
  CaseSettings set = settings_of(sc, "", "");
  clunk::MapOptions o;
  o.impacts = set.impacts;
  o.metrics = set.metrics;
  o.simulation = set.simulation;
  o.threads = threads;
  clunk::MapGrid grid = clunk::paper_map_grid();
  if (!sc.map_Tm_N_m.empty()) grid = {sc.map_Tm_N_m, sc.map_ratios};
  if (Tm) grid.Tm_N_m = *Tm;
  if (ratios) grid.ratios = *ratios;
  grid.validate(Tm || ratios ? "--tm/--ratios" : sc.source);
  clunk::MapResult r;
  {
    py::gil_scoped_release release;
    r = clunk::run_map(sc, grid, o);
  }
  py::dict d;
  d["element"] = sc.model->element(o.impacts.element).name;
  d["body"] = sc.model->inertias()[static_cast<std::size_t>(o.metrics.body)].name;
  d["Tm_N_m"] = r.grid.Tm_N_m;
  d["ratios"] = r.grid.ratios;
  py::list cases;
  for (const clunk::MapCase& c : r.cases) {
    py::dict cd = impacts_dict(c.impacts, &c.metrics);
    cd["j"] = c.j;
    cd["k"] = c.k;
    cd["Tm_N_m"] = c.Tm_N_m;
    cd["dTm_N_m"] = c.dTm_N_m;
    cd["events"] = c.events;
    cases.append(cd);
  }
  d["cases"] = cases;
  py::dict dev;
  for (const auto& [p, t] : r.deviations) {
    py::dict td;
    td["cases"] = t.cases;
    for (const auto& [k, v] : t.value) td[py::str(k)] = std::isnan(v) ? py::object(py::none()) : py::object(py::float_(v));
    dev[py::str(p)] = td;
  }
  d["deviations"] = dev;
  return d;
}

}  // namespace

PYBIND11_MODULE(_clunk, m) {
  m.doc() = "Native core of clunk (exact event-driven simulation of torsional systems with clearances).";

  py::register_exception<clunk::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<clunk::NumericalError>(m, "NumericalError", PyExc_RuntimeError);
  PYBIND11_NUMPY_DTYPE(EventRecord, t_s, element, from, to, friction);

  py::class_<PyScene>(m, "Scene", R"doc(A validated scene: model, excitation, initial state, time span, metric settings.

Build one with clunk.paper_scene(), clunk.load_scene(path) or clunk.parse_scene(text). A Scene is immutable:
with_parameters returns a new one. It pickles as its TOML text, source and assignments, so a Dask worker
rebuilds exactly the same scene.)doc")
      .def_property_readonly("source", [](const PyScene& s) { return s.scene->source; }, "File path, or '<paper scene>'.")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->name; }, "The scene's name.")
      .def_property_readonly("reference", [](const PyScene& s) { return s.scene->reference; }, "The scene's reference text.")
      .def_property_readonly("text", [](const PyScene& s) { return s.text; },
                             "The TOML text the scene was parsed from (before any with_parameters).")
      .def_property_readonly("assignments", [](const PyScene& s) { return s.steps; },
                             "The with_parameters steps applied to the parsed text, in order.")
      .def_property_readonly("t_begin", [](const PyScene& s) { return s.scene->t_begin_s; }, "Start time (s).")
      .def_property_readonly("t_end", [](const PyScene& s) { return s.scene->t_end_s; }, "End time (s).")
      .def_property_readonly("inertias", [](const PyScene& s) {
            std::vector<std::string> v;
            for (const auto& in : s.scene->model->inertias()) v.push_back(in.name);
            return v;
          }, "Inertia names, in model order (the columns of state arrays).")
      .def_property_readonly("elements", [](const PyScene& s) {
            std::vector<std::string> v;
            for (const auto& el : s.scene->model->elements()) v.push_back(el.name);
            return v;
          }, "Element names, in model order (Event 'element' indexes this list).")
      .def("parameter_paths", [](const PyScene& s) { return clunk::parameter_paths(*s.scene); },
           "Every numeric parameter path of the scene, in scene order (doc/scene-format.md, 'Parameter paths').")
      .def("get", [](const PyScene& s, const std::string& path) { return clunk::get_parameter(*s.scene, path); },
           py::arg("path"), "The value at a parameter path. InputError for an unknown path.")
      .def("with_parameters",
           [](const PyScene& s, const py::object& values) {
             std::vector<Assignments> steps = s.steps;
             steps.push_back(assignments_of(values));
             PyScene out{s.text, s.source, std::move(steps), nullptr};
             py::gil_scoped_release release;
             out.scene = std::make_shared<const clunk::Scene>(clunk::with_parameters(*s.scene, out.steps.back()));
             return out;
           },
           py::arg("values"),
           R"doc(A new scene with each parameter path set: a dict {path: value} or a list of (path, value) pairs.

All assignments apply at once and the scene is rebuilt through the scene file's own checks, so a value the
file would refuse (a negative clearance, tb < ta, ...) raises InputError with the same message.)doc")
      .def("__reduce__",
           [](const PyScene& s) {
             return py::make_tuple(py::module_::import("clunk").attr("_scene_from_state"),
                                   py::make_tuple(s.text, s.source, s.steps));
           },
           "Pickles as (TOML text, source, assignments): rebuilt by parsing the text and applying them again.")
      .def("__repr__", [](const PyScene& s) { return "<clunk.Scene '" + s.scene->name + "' from " + s.scene->source + ">"; });
  m.def("_scene_from_state", &make_scene, py::arg("text"), py::arg("source"), py::arg("assignments"),
        "The Scene that Scene.__reduce__ describes: the text parsed as `source`, each step of assignments applied.");

  m.def("paper_scene", [] { return make_scene(std::string(clunk::paper_scene_text()), "<paper scene>", {}); },
        "The embedded paper scene (doc/scenes/paper.toml), source '<paper scene>'.");
  m.def("parse_scene", [](std::string text, std::string source) { return make_scene(std::move(text), std::move(source), {}); },
        py::arg("text"), py::arg("source") = "<string>", "A scene from TOML text; errors name `source`.");
  m.def("load_scene", [](const std::string& path) {
          std::string text;
          {
            py::gil_scoped_release release;
            text = read_file(path);
          }
          return make_scene(std::move(text), path, {});
        }, py::arg("path"), "A scene from a TOML file (doc/scene-format.md); errors name the file, field and reason.");
  m.def("parse_assignment", [](const std::string& text, const std::string& source) { return clunk::parse_assignment(text, source); },
        py::arg("text"), py::arg("source") = "--set", "Parses 'PATH=VALUE' strictly, as the command line does.");

  py::class_<PySolution>(m, "Solution", R"doc(The exact piecewise solution of one simulation.

events: numpy structured array (t_s f8, element i4, from i1, to i1, friction ?); element indexes
Scene.elements, states are -1 (contact, negative side), 0 (in the gap), +1 (contact, positive side), or
where friction is true the friction states -1 (slip-), 0 (stick), +1 (slip+).)doc")
      .def_property_readonly("events", [](const PySolution& s) {
            const auto& ev = s.solution->events();
            py::array_t<EventRecord> a(static_cast<py::ssize_t>(ev.size()));
            auto w = a.mutable_unchecked<1>();
            for (std::size_t i = 0; i < ev.size(); ++i)
              w(static_cast<py::ssize_t>(i)) = {ev[i].t_s, ev[i].element, ev[i].from, ev[i].to, ev[i].friction};
            return a;
          }, "Every event, in time order: structured array t_s (s), element (index into elements), from, to, friction.")
      .def_property_readonly("elements", [](const PySolution& s) {
            std::vector<std::string> v;
            for (const auto& el : s.solution->model().elements()) v.push_back(el.name);
            return v;
          }, "Element names, in model order.")
      .def_property_readonly("inertias", [](const PySolution& s) {
            std::vector<std::string> v;
            for (const auto& in : s.solution->model().inertias()) v.push_back(in.name);
            return v;
          }, "Inertia names, in model order (the columns of states()).")
      .def_property_readonly("t_begin", [](const PySolution& s) { return s.solution->t_begin(); }, "Start time (s).")
      .def_property_readonly("t_end", [](const PySolution& s) { return s.solution->t_end(); }, "End time (s).")
      .def("__repr__", [](const PySolution& s) {
            return "<clunk.Solution of '" + s.scene->name + "': " + std::to_string(s.solution->events().size()) + " events, t = " +
                   clunk::shortest_number_text(s.solution->t_begin()) + " to " + clunk::shortest_number_text(s.solution->t_end()) + " s>";
          })
      .def_property_readonly("summary", [](const PySolution& s) { return summary_dict(s.solution->summary()); },
                             "The solver summary as a dict (the 'summary' object of `clunk simulate --json`).")
      .def("states",
           [](const PySolution& s, py::array_t<double, py::array::c_style | py::array::forcecast> times) {
             const auto t = times.unchecked<1>();
             const py::ssize_t n = t.shape(0), ni = s.solution->model().n_inertias();
             py::array_t<double> th({n, ni}), om({n, ni}), al({n, ni});
             auto a = th.mutable_unchecked<2>(), b = om.mutable_unchecked<2>(), c = al.mutable_unchecked<2>();
             std::vector<double> tv(static_cast<std::size_t>(n));
             for (py::ssize_t k = 0; k < n; ++k) tv[static_cast<std::size_t>(k)] = t(k);
             {
               py::gil_scoped_release release;
               for (py::ssize_t k = 0; k < n; ++k) {
                 const double tk = tv[static_cast<std::size_t>(k)];
                 if (!(tk >= s.solution->t_begin() && tk <= s.solution->t_end()))
                   throw clunk::InputError("states", "t", "time " + std::to_string(tk) + " s is outside the solution [" +
                                                              std::to_string(s.solution->t_begin()) + ", " +
                                                              std::to_string(s.solution->t_end()) + "] s");
                 const clunk::State st = s.solution->state(tk);
                 for (py::ssize_t i = 0; i < ni; ++i) {
                   a(k, i) = st.theta_rad(i);
                   b(k, i) = st.omega_rad_s(i);
                   c(k, i) = st.alpha_rad_s2(i);
                 }
               }
             }
             py::dict d;
             d["t_s"] = times;
             d["theta_rad"] = th;
             d["omega_rad_s"] = om;
             d["alpha_rad_s2"] = al;
             return d;
           },
           py::arg("times"),
           R"doc(The exact state at each time (s): a dict of arrays t_s (n), theta_rad, omega_rad_s, alpha_rad_s2
(n x inertias, columns in Scene.inertias order; the right limit at an event).)doc")
      .def("element_torques",
           [](const PySolution& s, py::array_t<double, py::array::c_style | py::array::forcecast> times) {
             const auto t = times.unchecked<1>();
             const clunk::Solution& sol = *s.solution;
             const py::ssize_t n = t.shape(0), ne = sol.model().n_elements();
             py::array_t<double> whole({n, ne}), fric({n, ne});
             py::array_t<std::int8_t> state({n, ne}), fstate({n, ne});
             auto a = whole.mutable_unchecked<2>(), b = fric.mutable_unchecked<2>();
             auto c = state.mutable_unchecked<2>(), d = fstate.mutable_unchecked<2>();
             std::vector<double> tv(static_cast<std::size_t>(n));
             for (py::ssize_t k = 0; k < n; ++k) tv[static_cast<std::size_t>(k)] = t(k);
             {
               py::gil_scoped_release release;
               for (py::ssize_t k = 0; k < n; ++k) {
                 const double tk = tv[static_cast<std::size_t>(k)];
                 if (!(tk >= sol.t_begin() && tk <= sol.t_end()))
                   throw clunk::InputError("element_torques", "t", "time " + std::to_string(tk) + " s is outside the solution [" +
                                                                      std::to_string(sol.t_begin()) + ", " +
                                                                      std::to_string(sol.t_end()) + "] s");
                 const clunk::Configuration& cfg = sol.configuration(tk);
                 for (py::ssize_t e = 0; e < ne; ++e) {
                   const int ei = static_cast<int>(e);
                   a(k, e) = sol.element_torque(ei, tk);
                   b(k, e) = sol.friction_torque(ei, tk);
                   c(k, e) = cfg.state[static_cast<std::size_t>(e)];
                   d(k, e) = clunk::Model::friction_state(cfg, ei);
                 }
               }
             }
             py::dict out;
             out["t_s"] = times;
             out["torque_N_m"] = whole;
             out["friction_N_m"] = fric;
             out["state"] = state;
             out["friction_state"] = fstate;
             return out;
           },
           py::arg("times"),
           R"doc(Every element's torque at each time (s): a dict of arrays t_s (n), torque_N_m (n x elements: the whole
torque, spring + damper + friction, the CSV's torque_ columns), friction_N_m (its friction part, 0 without
friction), state and friction_state (int8 codes of the CSV's state_ and friction_state_ columns), columns in
Solution.elements order; the right limit at an event.)doc")
      .def("energy_balance", [](const PySolution& s) {
            clunk::EnergyBalance e;
            {
              py::gil_scoped_release release;
              e = clunk::energy_balance(*s.solution);
            }
            using E = clunk::EnergyBalance;
            py::dict d = fields(e, "work_in_J", &E::work_in_J, "dissipated_J", &E::dissipated_J, "friction_J", &E::friction_J, "kinetic_begin_J",
                                &E::kinetic_begin_J, "kinetic_end_J", &E::kinetic_end_J, "potential_begin_J",
                                &E::potential_begin_J, "potential_end_J", &E::potential_end_J);
            d["residual_J"] = e.residual_J();
            return d;
          }, "Work in, dissipation in the dampers and in friction, energies (J).")
      .def("impacts",
           [](const PySolution& s, const std::string& element, const std::string& body) {
             const CaseSettings set = settings_of(*s.scene, element, body);
             clunk::ImpactAnalysis ia;
             std::map<std::string, clunk::ImpactMetrics> metrics;
             {
               py::gil_scoped_release release;
               ia = clunk::analyse_impacts(*s.solution, set.impacts);
               for (const clunk::Impact& im : ia.impacts)
                 if (!im.label.empty())
                   metrics[im.label] = clunk::impact_metrics(*s.solution, im,
                                                             clunk::contact_end(*s.solution, im, set.impacts.element), set.metrics);
             }
             return impacts_dict(ia, &metrics);
           },
           py::arg("element") = "", py::arg("body") = "",
           R"doc(Impacts of a clearance element classified (Q1, primary / secondary / single-sided), with Q2-Q7 and
Q7star at the labelled points d, e, g, h, keys as `clunk map --json` (t_s, Q2_J ... Q7star_rad_s2). element/body default to the scene's [metrics] (as `clunk map`).)doc");

  // pybind11 lets Python allocate an instance without constructing it (Scene.__new__(Scene)), whose methods
  // would then read uninitialised memory; and object.__reduce__ of its instances aborts. Scenes and solutions
  // come only from the module's functions: __new__ refuses, and a Solution does not pickle (its Scene does).
  const auto refuse_new = [](const char* cls, const char* how) {
    return py::cpp_function([cls, how](const py::args&, const py::kwargs&) -> py::object {
      throw py::type_error(std::string("clunk.") + cls + " cannot be created directly: " + how);
    });
  };
  m.attr("Scene").attr("__new__") = refuse_new("Scene", "use clunk.paper_scene(), clunk.load_scene() or clunk.parse_scene()");
  m.attr("Solution").attr("__new__") = refuse_new("Solution", "use clunk.simulate(scene)");
  const py::object solution_class = m.attr("Solution");
  solution_class.attr("__reduce__") = py::cpp_function(
      [](const py::object&) -> py::object {
        throw py::type_error("a clunk.Solution does not pickle: pickle its Scene and simulate it again");
      },
      py::is_method(solution_class));

  m.def("simulate", &run_simulate, py::arg("scene"), py::kw_only(), py::arg("t_end") = py::none(),
        py::arg("max_scan_intervals") = py::none(), py::arg("max_decomposition_bytes") = py::none(),
        R"doc(Exact simulation of a scene from its initial state over [t_begin, t_end], as `clunk simulate`.

t_end: end time (s) instead of the scene's; max_scan_intervals, max_decomposition_bytes: the work and
memory caps of the CLI's options of those names (NumericalError when reached). Raises InputError for a
bad value (e.g. t_end <= t_begin), NumericalError for numerical trouble.

    sol = clunk.simulate(clunk.paper_scene(), t_end=0.3)
    sol.events["t_s"][:3]   # the first event times (s))doc");
  m.def("modes", &modes_of, py::arg("scene"), py::arg("open") = std::vector<std::string>{},
        R"doc(Undamped and damped modes of the all-contact configuration, or with the named clearances open: a dict
as `clunk modes --json` (undamped_f_Hz and undamped_shapes as numpy arrays, damped shapes complex).)doc");
  m.def("_run_map", &run_map_of, py::arg("scene"), py::arg("Tm") = py::none(), py::arg("ratios") = py::none(),
        py::arg("threads") = 1, "The excitation map as nested dicts (clunk.excitation_map builds the DataFrames).");
  m.def("_run_sweep", &run_sweep_block, py::arg("scene"), py::arg("paths"), py::arg("values"), py::arg("first") = 0,
        py::arg("threads") = 1,
        R"doc(The C++ sweep (clunk sweep's table) of the cases in values (rows, one column per path), numbered from
first, on threads: a list of (name, type, values, missing) per column of the table, in order.)doc");
  m.def("_read_table", &read_table_columns, py::arg("path"),
        "A sweep table read by clunk sweep merge's reader: (columns, provenance JSON text or '').");
  m.def("_column_type", [](const std::string& name) { return type_name(clunk::column_type(name)); }, py::arg("name"),
        "The type of a sweep table column from its name: 'integer', 'real' or 'text' (parameter paths are real).");
  m.def("_sweep_columns",
        [](const std::vector<std::string>& paths) {
          std::vector<std::pair<std::string, std::string>> out;
          for (const clunk::Column& c : clunk::sweep_columns(clunk::Design{paths, {}})) out.emplace_back(c.name, type_name(c.type));
          return out;
        },
        py::arg("paths"), "The columns of a sweep's table over these paths: (name, type) pairs, in order.");
  m.def("_validate_design",
        [](const PyScene& s, const std::vector<std::string>& paths,
           const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
          const clunk::Design d = design_of(paths, values);
          py::gil_scoped_release release;
          clunk::validate_design(*s.scene, d, "design");
        },
        py::arg("scene"), py::arg("paths"), py::arg("values"),
        "Checks a design as the sweep does before running it (InputError naming 'design').");
  m.def("_grid_design",
        [](const std::vector<std::pair<std::string, py::object>>& axes) {
          std::vector<clunk::GridAxis> g;
          for (const auto& [path, v] : axes) {
            if (py::isinstance<py::str>(v)) g.push_back(clunk::parse_grid_axis(path + "=" + v.cast<std::string>(), "grid"));
            else g.push_back({path, v.cast<std::vector<double>>()});
          }
          const clunk::Design d = clunk::grid_design(g);
          return py::make_tuple(d.paths, d.cases);
        },
        py::arg("axes"),
        R"doc(The C++ grid design (clunk sweep --grid) of (path, values) axes, values a list of numbers or a spec
'a:b:n' / 'v1,v2,...' as --grid takes it: (paths, cases), the first path varying slowest.)doc");
}
