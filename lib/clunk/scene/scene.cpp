#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_toml.hpp"
#include "clunk/scene/toml_guard.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "clunk/errors.hpp"
#include "clunk/scene/torque_file.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw InputError(source_, field, reason);
  }

  void only_keys(const toml::table& t, const std::string& path, std::initializer_list<const char*> allowed) const {
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (auto&& [k, v] : t)
      if (!ok.count(std::string(k.str()))) fail(path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()), "unknown key");
  }

  std::optional<double> number(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (auto i = n->as_integer()) return static_cast<double>(i->get());
    if (auto f = n->as_floating_point()) {
      if (!std::isfinite(f->get())) fail(path + "." + key, "must be finite");
      return f->get();
    }
    fail(path + "." + key, "must be a number");
  }
  double required_number(const toml::table& t, const std::string& path, const char* key) const {
    auto v = number(t, path, key);
    if (!v) fail(path + "." + key, "is required");
    return *v;
  }
  std::optional<std::string> string(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (auto s = n->as_string()) return s->get();
    fail(path + "." + key, "must be a string");
  }
  std::string required_string(const toml::table& t, const std::string& path, const char* key) const {
    auto v = string(t, path, key);
    if (!v) fail(path + "." + key, "is required");
    return *v;
  }
  std::optional<bool> boolean(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return std::nullopt;
    if (auto b = n->as_boolean()) return b->get();
    fail(path + "." + key, "must be true or false");
  }
  std::vector<double> numbers(const toml::table& t, const std::string& path, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) fail(path + "." + key, "is required");
    const toml::array* a = n->as_array();
    if (!a) fail(path + "." + key, "must be an array of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      const std::string f = path + "." + key + "[" + std::to_string(i + 1) + "]";
      if (auto v = e.as_integer()) out.push_back(static_cast<double>(v->get()));
      else if (auto d = e.as_floating_point()) {
        if (!std::isfinite(d->get())) fail(f, "must be finite");
        out.push_back(d->get());
      } else fail(f, "must be a number");
    }
    return out;
  }
  // Tables of an array-of-tables key, or a single table.
  std::vector<const toml::table*> tables(const toml::table& t, const char* key, const std::string& path = "") const {
    const std::string field = path.empty() ? std::string(key) : path + "." + key;
    std::vector<const toml::table*> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    if (auto tb = n->as_table()) {
      out.push_back(tb);
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a) fail(field, "must be a table or an array of tables");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::table* e = a->get(i)->as_table();
      if (!e) fail(field + "[" + std::to_string(i + 1) + "]", "must be a table");
      out.push_back(e);
    }
    return out;
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// Names of inertias and elements become CSV columns, parameter paths (element.k23.k), dataset and figure
// labels: letters, digits, '_' and '-', starting with a letter or '_', at most 64 characters.
std::string checked_name(const Reader& r, const std::string& field, std::string name) {
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; };
  const bool ok = !name.empty() && name.size() <= 64 && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                  std::all_of(name.begin(), name.end(), word);
  if (!ok) r.fail(field, "must be 1-64 letters, digits, '_' or '-', starting with a letter or '_'");
  return name;
}

// The scene's free text is shown on terminals and in reports: no control character (C0, DEL or C1: ESC,
// BEL, NUL, U+009B...), each of which a terminal acts on or XML forbids. A multi-line reference may keep
// its line breaks and tabs (`lines`); a name is one line.
std::string checked_text(const Reader& r, const std::string& field, std::string text, bool lines) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const bool c1 = c == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(text[i + 1]) <= 0x9F;
    const bool allowed = lines && (c == '\n' || c == '\t' || c == '\r');
    if ((c < 0x20 && !allowed) || c == 0x7F || c1)
      r.fail(field, "contains a control character (byte " + std::to_string(i + 1) + ")" + (lines ? "" : " or a line break") + "; names are plain text");
  }
  return text;
}

int inertia_index(const Reader& r, const std::vector<Inertia>& in, const std::string& field, const std::string& name) {
  for (std::size_t i = 0; i < in.size(); ++i)
    if (in[i].name == name) return static_cast<int>(i);
  r.fail(field, "names no inertia: '" + name + "'");
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source, InitialCheck check) {
  check_toml_text(text, source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << "line " << e.source().begin.line;
    throw InputError(source, where.str(), std::string(e.description()));
  }
  return scene_from_toml(root, source, check);
}

Scene scene_from_toml(const toml::table& root, const std::string& source, InitialCheck check) {
  Reader r(source);
  r.only_keys(root, "", {"name", "reference", "inertia", "element", "excitation", "initial", "time", "metrics", "map", "vehicle"});

  Scene sc;
  sc.source = source;
  sc.name = checked_text(r, "name", r.string(root, "", "name").value_or(""), false);
  sc.reference = checked_text(r, "reference", r.string(root, "", "reference").value_or(""), true);

  std::vector<Inertia> inertias;
  const auto itabs = r.tables(root, "inertia");
  if (itabs.empty()) r.fail("inertia", "at least one [[inertia]] is required");
  for (std::size_t i = 0; i < itabs.size(); ++i) {
    const std::string path = "inertia[" + std::to_string(i + 1) + "]";
    r.only_keys(*itabs[i], path, {"name", "J"});
    inertias.push_back({checked_name(r, path + ".name", r.required_string(*itabs[i], path, "name")),
                        r.required_number(*itabs[i], path, "J")});
  }

  std::vector<Element> elements;
  const auto etabs = r.tables(root, "element");
  for (std::size_t i = 0; i < etabs.size(); ++i) {
    const toml::table& t = *etabs[i];
    const std::string path = "element[" + std::to_string(i + 1) + "]";
    r.only_keys(t, path, {"name", "from", "to", "ratio", "twist", "k", "c", "clearance", "curve", "damper_in_gap", "friction"});
    Element el;
    el.name = checked_name(r, path + ".name", r.required_string(t, path, "name"));
    if (t.get("twist")) {
      for (const char* k : {"from", "to", "ratio"})
        if (t.get(k)) r.fail(path + "." + k, "an element has from/to (and ratio) or a twist list, not both");
      const auto terms = r.tables(t, "twist", path);
      if (terms.empty()) r.fail(path + ".twist", "needs at least one term");
      for (std::size_t j = 0; j < terms.size(); ++j) {
        const std::string tp = path + ".twist[" + std::to_string(j + 1) + "]";
        r.only_keys(*terms[j], tp, {"inertia", "gain"});
        el.twist.push_back({inertia_index(r, inertias, tp + ".inertia", r.required_string(*terms[j], tp, "inertia")),
                            r.required_number(*terms[j], tp, "gain")});
      }
    } else {
      el.a = inertia_index(r, inertias, path + ".from", r.required_string(t, path, "from"));
      const std::string to = r.required_string(t, path, "to");
      el.b = to == "ground" ? kGround : inertia_index(r, inertias, path + ".to", to);
      el.ratio = r.number(t, path, "ratio").value_or(1.0);
    }
    if (const toml::node* cn = t.get("curve")) {
      for (const char* k : {"k", "clearance"})
        if (t.get(k)) r.fail(path + "." + k, "an element has k (and clearance) or a curve, not both");
      const toml::table* ct = cn->as_table();
      const std::string cp = path + ".curve";
      if (!ct) r.fail(cp, "must be a table { twist = [...], torque = [...] }");
      r.only_keys(*ct, cp, {"twist", "torque", "damping"});
      SpringCurve cv;
      cv.twist_rad = r.numbers(*ct, cp, "twist");
      cv.torque_N_m = r.numbers(*ct, cp, "torque");
      if (ct->get("damping")) cv.damping_N_m_s_per_rad = r.numbers(*ct, cp, "damping");
      el.curve = std::move(cv);
    } else {
      el.k_N_m_per_rad = r.required_number(t, path, "k");
      el.clearance_rad = r.number(t, path, "clearance").value_or(0.0);
    }
    el.c_N_m_s_per_rad = r.number(t, path, "c").value_or(0.0);
    el.damper_in_gap = r.boolean(t, path, "damper_in_gap").value_or(true);
    el.friction_N_m = r.number(t, path, "friction").value_or(0.0);
    elements.push_back(el);
  }
  sc.model = std::make_shared<const Model>(inertias, elements, source);
  const int n = sc.model->n_inertias();

  // time
  if (const toml::node* tn = root.get("time")) {
    const toml::table* t = tn->as_table();
    if (!t) r.fail("time", "must be a table");
    r.only_keys(*t, "time", {"t_begin", "t_end"});
    sc.t_begin_s = r.number(*t, "time", "t_begin").value_or(0.0);
    sc.t_end_s = r.number(*t, "time", "t_end").value_or(0.5);
  }
  for (const auto& [key, v] : {std::pair{"time.t_begin", sc.t_begin_s}, std::pair{"time.t_end", sc.t_end_s}})
    if (!(std::abs(v) <= kMaxAbsTime_s))
      r.fail(key, "must be within +-" + number_text(kMaxAbsTime_s) +
                      " s (beyond it double precision cannot resolve event times to 1e-10 s), got " + number_text(v));
  if (!(sc.t_end_s > sc.t_begin_s)) r.fail("time.t_end", "must be greater than time.t_begin");

  // excitation
  std::vector<TorqueChannel> channels;
  const auto xtabs = r.tables(root, "excitation");
  for (std::size_t i = 0; i < xtabs.size(); ++i) {
    const toml::table& t = *xtabs[i];
    const std::string path = xtabs.size() == 1 && root.get("excitation")->is_table() ? "excitation"
                                                                                       : "excitation[" + std::to_string(i + 1) + "]";
    const std::string type = r.required_string(t, path, "type");
    const int inertia = inertia_index(r, inertias, path + ".inertia", r.required_string(t, path, "inertia"));
    if (type == "ramp") {
      r.only_keys(t, path, {"type", "inertia", "Tm", "dTm", "ta", "tb"});
      RampParameters rp{inertia, r.required_number(t, path, "Tm"), r.required_number(t, path, "dTm"),
                        r.required_number(t, path, "ta"), r.required_number(t, path, "tb")};
      if (rp.ta_s < 0.0) r.fail(path + ".ta", "must be >= 0");
      if (rp.tb_s < rp.ta_s) r.fail(path + ".tb", "must be >= ta");
      channels.push_back({inertia, {{rp.ta_s, rp.Tm_N_m}, {rp.tb_s, rp.Tm_N_m + rp.dTm_N_m}}});
      sc.excitation_ramps.push_back(rp);
      sc.excitation_files.push_back(std::nullopt);
      if (xtabs.size() == 1) sc.ramp = rp;
    } else if (type == "table") {
      r.only_keys(t, path, {"type", "inertia", "t", "torque"});
      const std::vector<double> ts = r.numbers(t, path, "t"), qs = r.numbers(t, path, "torque");
      if (ts.empty()) r.fail(path + ".t", "needs at least one breakpoint");
      if (ts.size() != qs.size()) r.fail(path + ".torque", "must have as many entries as t");
      TorqueChannel ch{inertia, {}};
      for (std::size_t k = 0; k < ts.size(); ++k) {
        const std::string tk = path + ".t[" + std::to_string(k + 1) + "]";
        if (k > 0 && ts[k] < ts[k - 1]) r.fail(tk, "times must be non-decreasing");
        if (k > 1 && ts[k] == ts[k - 2]) r.fail(tk, "at most two breakpoints may share a time");
        ch.points.push_back({ts[k], qs[k]});
      }
      channels.push_back(ch);
      sc.excitation_ramps.push_back(std::nullopt);
      sc.excitation_files.push_back(std::nullopt);
    } else if (type == "file") {
      r.only_keys(t, path, {"type", "inertia", "file", "time", "column", "scale", "offset", "interpolation", "sha256"});
      TorqueFileParameters f{inertia, r.required_string(t, path, "file"), r.required_string(t, path, "time"),
                             r.required_string(t, path, "column"), r.number(t, path, "scale").value_or(1.0),
                             r.number(t, path, "offset").value_or(0.0), false, r.string(t, path, "sha256").value_or("")};
      const std::string interpolation = r.string(t, path, "interpolation").value_or("linear");
      if (interpolation != "linear" && interpolation != "previous")
        r.fail(path + ".interpolation", "must be \"linear\" or \"previous\", got \"" + interpolation + "\"");
      f.previous = interpolation == "previous";
      channels.push_back({inertia, read_torque_trace(f, source, path, sc.t_begin_s, sc.t_end_s)});
      sc.excitation_ramps.push_back(std::nullopt);
      sc.excitation_files.push_back(std::move(f));
    } else {
      r.fail(path + ".type", "must be \"ramp\", \"table\" or \"file\", got \"" + type + "\"");
    }
  }
  sc.excitation = Excitation(channels, n, source);

  // initial state
  sc.theta0_rad = Eigen::VectorXd::Zero(n);
  sc.omega0_rad_s = Eigen::VectorXd::Zero(n);
  if (const toml::node* in = root.get("initial")) {
    const toml::table* t = in->as_table();
    if (!t) r.fail("initial", "must be a table");
    const std::string type = r.string(*t, "initial", "type").value_or("static");
    if (type == "static") {
      r.only_keys(*t, "initial", {"type"});
      sc.static_initial = true;
    } else if (type == "given") {
      r.only_keys(*t, "initial", {"type", "theta", "omega"});
      sc.static_initial = false;
      const std::vector<double> th = r.numbers(*t, "initial", "theta");
      if (static_cast<int>(th.size()) != n) r.fail("initial.theta", "must have one entry per inertia (" + std::to_string(n) + ")");
      sc.theta0_rad = Eigen::Map<const Eigen::VectorXd>(th.data(), n);
      if (t->get("omega")) {
        const std::vector<double> om = r.numbers(*t, "initial", "omega");
        if (static_cast<int>(om.size()) != n) r.fail("initial.omega", "must have one entry per inertia (" + std::to_string(n) + ")");
        sc.omega0_rad_s = Eigen::Map<const Eigen::VectorXd>(om.data(), n);
      }
    } else if (type == "steady") {
      r.only_keys(*t, "initial", {"type", "speed", "speed_inertia"});
      sc.static_initial = false;
      sc.steady_initial = true;
      const std::optional<double> speed = r.number(*t, "initial", "speed");
      const std::optional<std::string> at = r.string(*t, "initial", "speed_inertia");
      if (speed && !at) r.fail("initial.speed_inertia", "is required with initial.speed (the inertia whose speed it is)");
      if (at && !speed) r.fail("initial.speed", "is required with initial.speed_inertia");
      if (speed) sc.initial_speed = RigidSpeed{inertia_index(r, inertias, "initial.speed_inertia", *at), *speed};
    } else {
      r.fail("initial.type", "must be \"static\", \"steady\" or \"given\", got \"" + type + "\"");
    }
  }
  if (const toml::node* mn = root.get("metrics")) {
    const toml::table* t = mn->as_table();
    if (!t) r.fail("metrics", "must be a table");
    r.only_keys(*t, "metrics", {"element", "body", "tw1", "tw2", "min_depth"});
    if (auto e = r.string(*t, "metrics", "element")) {
      auto idx = sc.model->find_element(*e);
      if (!idx) r.fail("metrics.element", "names no element: '" + *e + "'");
      if (!sc.model->element(*idx).has_clearance()) r.fail("metrics.element", "'" + *e + "' has no clearance");
      sc.metrics.element = *idx;
    }
    if (auto b = r.string(*t, "metrics", "body")) sc.metrics.body = inertia_index(r, inertias, "metrics.body", *b);
    sc.metrics.tw1_s = r.number(*t, "metrics", "tw1").value_or(0.002);
    sc.metrics.tw2_s = r.number(*t, "metrics", "tw2").value_or(0.002);
    sc.metrics.min_depth_fraction = r.number(*t, "metrics", "min_depth").value_or(0.0);
    if (!(sc.metrics.tw1_s > 0.0)) r.fail("metrics.tw1", "must be > 0");
    if (!(sc.metrics.tw2_s > 0.0)) r.fail("metrics.tw2", "must be > 0");
    if (!(sc.metrics.min_depth_fraction >= 0.0 && sc.metrics.min_depth_fraction <= 1.0))
      r.fail("metrics.min_depth", "must be within [0, 1]");
  }
  if (const toml::node* vn = root.get("vehicle")) {
    const toml::table* t = vn->as_table();
    if (!t) r.fail("vehicle", "must be a table");
    r.only_keys(*t, "vehicle", {"body", "wheel_radius"});
    VehicleSettings v;
    v.body = inertia_index(r, inertias, "vehicle.body", r.required_string(*t, "vehicle", "body"));
    v.wheel_radius_m = r.required_number(*t, "vehicle", "wheel_radius");
    if (!(v.wheel_radius_m > 0.0)) r.fail("vehicle.wheel_radius", "must be > 0 (m)");
    // A bound far above any wheel, so that a * r and its jerk stay finite for every resolvable state.
    if (v.wheel_radius_m > 100.0) r.fail("vehicle.wheel_radius", "must be <= 100 (m)");
    sc.vehicle = v;
  }
  if (const toml::node* mp = root.get("map")) {
    const toml::table* t = mp->as_table();
    if (!t) r.fail("map", "must be a table");
    r.only_keys(*t, "map", {"Tm", "ratio"});
    sc.map_Tm_N_m = r.numbers(*t, "map", "Tm");
    sc.map_ratios = r.numbers(*t, "map", "ratio");
    for (std::size_t j = 0; j < sc.map_Tm_N_m.size(); ++j)
      if (sc.map_Tm_N_m[j] == 0.0) r.fail("map.Tm[" + std::to_string(j + 1) + "]", "must be non-zero");
    if (sc.map_Tm_N_m.empty()) r.fail("map.Tm", "needs at least one value");
    if (sc.map_ratios.empty()) r.fail("map.ratio", "needs at least one value");
    if (sc.map_Tm_N_m.size() * sc.map_ratios.size() > 10000) r.fail("map", "too large (at most 10000 cases)");
  }
  if (check == InitialCheck::defer) return sc;
  // A static problem that cannot be solved is an input error, and so are angles that cannot resolve the
  // clearances (Model::max_resolvable_angle_rad), whether given or the static twist of huge torques.
  const InitialState x0 = sc.initial_state();
  const double max_angle = sc.model->max_resolvable_angle_rad();
  const double th = x0.theta_rad.cwiseAbs().maxCoeff(), om = x0.omega_rad_s.cwiseAbs().maxCoeff();
  const std::string beyond = " rad, beyond " + number_text(max_angle) +
                             " rad, where double precision can no longer resolve the smallest clearance";
  if (!(th <= max_angle))
    r.fail(sc.static_initial ? "initial.type" : "initial.theta",
           (sc.static_initial ? "the static initial state (eq 9-10) reaches " : "reaches ") + number_text(th) + beyond);
  if (!(th + om * (sc.t_end_s - sc.t_begin_s) <= max_angle))
    r.fail(sc.steady_initial ? "initial.speed" : "initial.omega",
           "turns the model by |omega| (t_end - t_begin) to " + number_text(th + om * (sc.t_end_s - sc.t_begin_s)) + beyond);
  if (sc.steady_initial) {  // the steady state accelerates: theta grows by |alpha| T^2 / 2 more
    const double T = sc.t_end_s - sc.t_begin_s, reach = th + om * T + 0.5 * x0.alpha_rad_s2.cwiseAbs().maxCoeff() * T * T;
    if (!(reach <= max_angle))
      r.fail("initial.type", "the steady state accelerates the model to " + number_text(reach) + " rad by t_end" + beyond);
  }
  return sc;
}

InitialState Scene::initial_state() const {
  if (static_initial) return static_initial_state(*model, excitation, t_begin_s, source);
  if (steady_initial) return steady_initial_state(*model, excitation, t_begin_s, initial_speed, source);
  return InitialState{theta0_rad, omega0_rad_s, std::nullopt};
}

Scene Scene::with_ramp(double Tm, double dTm) const {
  if (!ramp) throw InputError(source, "excitation.type", "a ramp excitation is required to set Tm and dTm");
  if (!std::isfinite(Tm)) throw InputError(source, "excitation.Tm", "must be finite");
  if (!std::isfinite(dTm)) throw InputError(source, "excitation.dTm", "must be finite");
  Scene s = *this;
  s.ramp->Tm_N_m = Tm;
  s.ramp->dTm_N_m = dTm;
  if (s.excitation_ramps.size() == 1 && s.excitation_ramps[0]) s.excitation_ramps[0] = s.ramp;
  s.excitation = Excitation::ramp(ramp->inertia, model->n_inertias(), Tm, dTm, ramp->ta_s, ramp->tb_s, source);
  return s;
}

Scene load_scene(const std::string& path, InitialCheck check) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "file", "cannot be opened");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path, check);
}

}  // namespace clunk
