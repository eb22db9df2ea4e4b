#include "clunk/scene/parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <system_error>
#include <variant>

#include "clunk/errors.hpp"
#include "clunk/scene/scene_toml.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

const char* const kSetSuffix = " (--set)";

std::string joined(const std::vector<std::string>& parts, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += sep;
    out += parts[i];
  }
  return out;
}

// The ramp (eq 4) that excitation channel i was given as, if any (Scene::ramp marks a single ramp).
std::optional<RampParameters> channel_ramp(const Scene& sc, std::size_t i) {
  if (sc.excitation.channels().size() == 1 && sc.ramp) return sc.ramp;
  if (i < sc.excitation_ramps.size()) return sc.excitation_ramps[i];
  return std::nullopt;
}

toml::array number_array(const double* v, std::size_t n) {
  toml::array a;
  for (std::size_t j = 0; j < n; ++j) a.push_back(v[j]);
  return a;
}
toml::array number_array(const std::vector<double>& v) { return number_array(v.data(), v.size()); }
toml::array number_array(const Eigen::VectorXd& v) { return number_array(v.data(), static_cast<std::size_t>(v.size())); }

// The scene as the TOML table of a file that parses to it: every number a float, every excitation an
// [[excitation]] entry. scene_from_toml of this table rebuilds the scene.
toml::table scene_table(const Scene& sc) {
  const Model& m = *sc.model;
  const auto name_of = [&](int i) { return m.inertias()[static_cast<std::size_t>(i)].name; };
  toml::table root{{"name", sc.name}, {"reference", sc.reference}};
  toml::array inertias;
  for (const Inertia& in : m.inertias()) inertias.push_back(toml::table{{"name", in.name}, {"J", in.J_kg_m2}});
  root.insert("inertia", std::move(inertias));
  toml::array elements;
  for (const Element& el : m.elements()) {
    toml::table t{{"name", el.name}};
    if (el.twist.empty()) {
      t.insert("from", name_of(el.a));
      t.insert("to", el.b == kGround ? std::string("ground") : name_of(el.b));
      if (el.b != kGround) t.insert("ratio", el.ratio);  // a grounded element has no ratio
    } else {
      toml::array terms;
      for (const TwistTerm& term : el.twist) terms.push_back(toml::table{{"inertia", name_of(term.inertia)}, {"gain", term.gain}});
      t.insert("twist", std::move(terms));
    }
    if (el.curve) {
      toml::table cv{{"twist", number_array(el.curve->twist_rad)}, {"torque", number_array(el.curve->torque_N_m)}};
      if (!el.curve->damping_N_m_s_per_rad.empty()) cv.insert("damping", number_array(el.curve->damping_N_m_s_per_rad));
      t.insert("curve", std::move(cv));
    } else {
      t.insert("k", el.k_N_m_per_rad);
      t.insert("clearance", el.clearance_rad);
    }
    t.insert("c", el.c_N_m_s_per_rad);
    t.insert("damper_in_gap", el.damper_in_gap);
    t.insert("friction", el.friction_N_m);
    elements.push_back(std::move(t));
  }
  if (!elements.empty()) root.insert("element", std::move(elements));
  toml::array excitation;
  for (std::size_t i = 0; i < sc.excitation.channels().size(); ++i) {
    const TorqueChannel& ch = sc.excitation.channels()[i];
    if (sc.excitation_files.size() == sc.excitation.channels().size() && sc.excitation_files[i]) {
      const TorqueFileParameters& f = *sc.excitation_files[i];
      excitation.push_back(toml::table{{"type", "file"}, {"inertia", name_of(ch.inertia)}, {"file", f.file},
                                       {"time", f.time_column}, {"column", f.torque_column}, {"scale", f.scale},
                                       {"offset", f.offset_N_m}, {"interpolation", f.previous ? "previous" : "linear"},
                                       {"sha256", f.sha256}});
    } else if (const auto rp = channel_ramp(sc, i)) {
      excitation.push_back(toml::table{{"type", "ramp"}, {"inertia", name_of(ch.inertia)}, {"Tm", rp->Tm_N_m},
                                       {"dTm", rp->dTm_N_m}, {"ta", rp->ta_s}, {"tb", rp->tb_s}});
    } else {
      std::vector<double> ts, qs;
      for (const Breakpoint& p : ch.points) {
        ts.push_back(p.t_s);
        qs.push_back(p.torque_N_m);
      }
      excitation.push_back(toml::table{{"type", "table"}, {"inertia", name_of(ch.inertia)},
                                       {"t", number_array(ts)}, {"torque", number_array(qs)}});
    }
  }
  if (!excitation.empty()) root.insert("excitation", std::move(excitation));
  if (sc.static_initial)
    root.insert("initial", toml::table{{"type", "static"}});
  else if (sc.steady_initial && sc.initial_speed)
    root.insert("initial", toml::table{{"type", "steady"}, {"speed", sc.initial_speed->speed_rad_s},
                                       {"speed_inertia", name_of(sc.initial_speed->inertia)}});
  else if (sc.steady_initial)
    root.insert("initial", toml::table{{"type", "steady"}});
  else
    root.insert("initial", toml::table{{"type", "given"}, {"theta", number_array(sc.theta0_rad)},
                                       {"omega", number_array(sc.omega0_rad_s)}});
  root.insert("time", toml::table{{"t_begin", sc.t_begin_s}, {"t_end", sc.t_end_s}});
  toml::table metrics{{"tw1", sc.metrics.tw1_s}, {"tw2", sc.metrics.tw2_s}, {"min_depth", sc.metrics.min_depth_fraction}};
  if (sc.metrics.element) metrics.insert("element", m.element(*sc.metrics.element).name);
  if (sc.metrics.body) metrics.insert("body", name_of(*sc.metrics.body));
  root.insert("metrics", std::move(metrics));
  if (!sc.map_Tm_N_m.empty() || !sc.map_ratios.empty())
    root.insert("map", toml::table{{"Tm", number_array(sc.map_Tm_N_m)}, {"ratio", number_array(sc.map_ratios)}});
  return root;
}

// One numeric value of a scene table and its parameter path.
struct Slot {
  std::string path;
  toml::value<double>* value;
};

std::vector<toml::table*> tables_of(toml::table& root, const char* key) {
  std::vector<toml::table*> out;
  if (toml::array* a = root.get_as<toml::array>(key))
    for (toml::node& n : *a) out.push_back(n.as_table());
  return out;
}

void add_keys(std::vector<Slot>& out, const std::string& prefix, toml::table& t, std::initializer_list<const char*> keys) {
  for (const char* k : keys) out.push_back({prefix + "." + k, t.get_as<double>(k)});
}

// The entries of t[key], labelled by `labels` or else by their 0-based index.
void add_array(std::vector<Slot>& out, const std::string& prefix, toml::table& t, const char* key,
               const std::vector<std::string>* labels = nullptr) {
  toml::array& a = *t.get_as<toml::array>(key);
  for (std::size_t j = 0; j < a.size(); ++j)
    out.push_back({prefix + "." + key + "." + (labels ? (*labels)[j] : std::to_string(j)), a.get(j)->as_floating_point()});
}

// The names of the [[inertia]] or [[element]] entries.
std::vector<std::string> names_of(toml::table& root, const char* key) {
  std::vector<std::string> names;
  for (toml::table* t : tables_of(root, key)) names.push_back(t->get_as<std::string>("name")->get());
  return names;
}

// Every numeric parameter of a table made by scene_table, in scene order.
std::vector<Slot> slots(toml::table& root) {
  std::vector<Slot> out;
  const std::vector<std::string> inertias = names_of(root, "inertia"), elements = names_of(root, "element");
  const std::vector<toml::table*> itabs = tables_of(root, "inertia"), etabs = tables_of(root, "element");
  for (std::size_t i = 0; i < itabs.size(); ++i) add_keys(out, "inertia." + inertias[i], *itabs[i], {"J"});
  for (std::size_t e = 0; e < etabs.size(); ++e) {
    const std::string prefix = "element." + elements[e];
    toml::table& el = *etabs[e];
    if (el.get("curve")) {
      toml::table& cv = *el.get_as<toml::table>("curve");
      add_array(out, prefix + ".curve", cv, "twist");
      add_array(out, prefix + ".curve", cv, "torque");
      if (cv.get("damping")) add_array(out, prefix + ".curve", cv, "damping");
      add_keys(out, prefix, el, {"c", "friction"});
    } else {
      add_keys(out, prefix, el, {"k", "c", "clearance", "friction"});
    }
    if (el.get("ratio")) add_keys(out, prefix, el, {"ratio"});
    if (toml::array* terms = el.get_as<toml::array>("twist"))
      for (toml::node& n : *terms)
        out.push_back({prefix + ".twist." + n.as_table()->get_as<std::string>("inertia")->get(),
                       n.as_table()->get_as<double>("gain")});
  }
  const std::vector<toml::table*> xtabs = tables_of(root, "excitation");
  for (std::size_t i = 0; i < xtabs.size(); ++i) {
    const std::string prefix = "excitation." + std::to_string(i);
    const std::string& type = xtabs[i]->get_as<std::string>("type")->get();
    if (type == "ramp") {
      add_keys(out, prefix, *xtabs[i], {"Tm", "dTm", "ta", "tb"});
    } else if (type == "file") {
      add_keys(out, prefix, *xtabs[i], {"scale", "offset"});
    } else {
      add_array(out, prefix, *xtabs[i], "t");
      add_array(out, prefix, *xtabs[i], "torque");
    }
  }
  toml::table& initial = *root.get_as<toml::table>("initial");
  if (initial.get_as<std::string>("type")->get() == "given") {
    add_array(out, "initial", initial, "theta", &inertias);
    add_array(out, "initial", initial, "omega", &inertias);
  }
  if (initial.get("speed")) add_keys(out, "initial", initial, {"speed"});
  add_keys(out, "time", *root.get_as<toml::table>("time"), {"t_begin", "t_end"});
  add_keys(out, "metrics", *root.get_as<toml::table>("metrics"), {"tw1", "tw2", "min_depth"});
  if (toml::table* map = root.get_as<toml::table>("map")) {
    add_array(out, "map", *map, "Tm");
    add_array(out, "map", *map, "ratio");
  }
  return out;
}

std::vector<std::string> paths_of(const std::vector<Slot>& s) {
  std::vector<std::string> out;
  for (const Slot& x : s) out.push_back(x.path);
  return out;
}

constexpr const char* kNamePaths[] = {"metrics.element", "metrics.body"};

// The paths an unknown path's error lists: the numeric ones with the name paths after the metrics' numbers.
std::vector<std::string> listed_paths(const std::vector<Slot>& s) {
  std::vector<std::string> out = paths_of(s);
  const auto at = std::find(out.begin(), out.end(), "metrics.min_depth");
  out.insert(at == out.end() ? out.end() : at + 1, std::begin(kNamePaths), std::end(kNamePaths));
  return out;
}

Slot& find_slot(std::vector<Slot>& s, std::string_view path, const Scene& sc) {
  for (Slot& x : s)
    if (x.path == path) return x;
  throw InputError(sc.source + kSetSuffix, std::string(path),
                   "unknown parameter path; valid paths: " + compact_paths(listed_paths(s)));
}

// Assigns one value to the table of scene_table: a name to [metrics], a number to its slot.
void assign(toml::table& root, std::vector<Slot>& s, const ParameterAssignment& a, const Scene& sc) {
  const auto& [path, value] = a;
  if (is_name_parameter_path(path)) {
    const std::string* name = std::get_if<std::string>(&value);
    if (!name) throw InputError(sc.source + kSetSuffix, path, "takes a name, got the number " + parameter_value_text(value));
    root.get_as<toml::table>("metrics")->insert_or_assign(path.substr(std::string_view("metrics.").size()), *name);
    return;
  }
  Slot& slot = find_slot(s, path, sc);
  const double* v = std::get_if<double>(&value);
  if (!v) throw InputError(sc.source + kSetSuffix, path, "must be a number, got '" + std::get<std::string>(value) + "'");
  slot.value->get() = *v;
}

// A field of the scene parser's errors for a table from scene_table ("element[2].k", "excitation[1].t[3]",
// "initial.theta[2]") as a parameter path ("element.k23.k", "excitation.0.t.2", "initial.theta.J2").
std::string parameter_field(const std::string& field, toml::table& root) {
  struct Token {
    std::string text;
    bool index;  // from "[N]": text is N-1
  };
  std::vector<Token> tokens;
  std::string cur;
  for (std::size_t p = 0; p < field.size(); ++p) {
    const char c = field[p];
    if (c == '.' || c == '[') {
      if (!cur.empty()) tokens.push_back({cur, false});
      cur.clear();
      if (c == '[') {
        const std::size_t close = field.find(']', p);
        if (close == std::string::npos) return field;
        tokens.push_back({std::to_string(std::stoul(field.substr(p + 1, close - p - 1)) - 1), true});
        p = close;
      }
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) tokens.push_back({cur, false});
  const auto name = [](const std::vector<std::string>& names, const Token& t) {
    const std::size_t j = std::stoul(t.text);
    return j < names.size() ? names[j] : t.text;
  };
  std::vector<std::string> out;
  for (std::size_t k = 0; k < tokens.size(); ++k) {
    std::string seg = tokens[k].text;
    if (k == 1 && tokens[k].index && tokens[0].text == "inertia") seg = name(names_of(root, "inertia"), tokens[k]);
    else if (k == 1 && tokens[k].index && tokens[0].text == "element") seg = name(names_of(root, "element"), tokens[k]);
    else if (k == 2 && tokens[k].index && tokens[0].text == "initial") seg = name(names_of(root, "inertia"), tokens[k]);
    else if (seg == "points" && tokens[0].text == "excitation") seg = "t";
    out.push_back(std::move(seg));
  }
  return joined(out, ".");
}

bool is_index(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Alternatives of one path segment: "a" or "{a,b}", consecutive indices as "{0..9}".
std::string alternatives(const std::vector<std::string>& alt) {
  if (alt.size() == 1) return alt[0];
  bool run = alt.size() >= 3;
  for (std::size_t j = 0; run && j < alt.size(); ++j)
    run = is_index(alt[j]) && alt[j] == std::to_string(std::stoul(alt[0]) + j);
  if (run) return "{" + alt.front() + ".." + alt.back() + "}";
  return "{" + joined(alt, ",") + "}";
}

}  // namespace

std::string compact_paths(const std::vector<std::string>& paths) {
  using Path = std::vector<std::vector<std::string>>;  // segments, each a list of alternatives
  std::vector<Path> items;
  std::size_t depth = 0;
  for (const std::string& p : paths) {
    Path segs;
    std::size_t start = 0;
    for (std::size_t dot; (dot = p.find('.', start)) != std::string::npos; start = dot + 1) segs.push_back({p.substr(start, dot - start)});
    segs.push_back({p.substr(start)});
    depth = std::max(depth, segs.size());
    items.push_back(std::move(segs));
  }
  // Merge neighbours that differ in segment s only, deepest segment first.
  for (std::size_t s = depth; s-- > 0;) {
    std::vector<Path> merged;
    for (Path& it : items) {
      bool same = !merged.empty() && merged.back().size() == it.size() && s < it.size();
      for (std::size_t k = 0; same && k < it.size(); ++k) same = k == s || merged.back()[k] == it[k];
      if (same)
        merged.back()[s].insert(merged.back()[s].end(), it[s].begin(), it[s].end());
      else
        merged.push_back(std::move(it));
    }
    items = std::move(merged);
  }
  std::vector<std::string> out;
  for (const Path& it : items) {
    std::vector<std::string> segs;
    for (const auto& alt : it) segs.push_back(alternatives(alt));
    out.push_back(joined(segs, "."));
  }
  return joined(out, ", ");
}

std::vector<std::string> parameter_paths(const Scene& scene) {
  toml::table root = scene_table(scene);
  return paths_of(slots(root));
}

double get_parameter(const Scene& scene, std::string_view path) {
  toml::table root = scene_table(scene);
  std::vector<Slot> s = slots(root);
  return find_slot(s, path, scene).value->get();
}

bool is_name_parameter_path(std::string_view path) {
  return std::find(std::begin(kNamePaths), std::end(kNamePaths), path) != std::end(kNamePaths);
}

std::string parameter_value_text(const ParameterValue& value) {
  if (const double* v = std::get_if<double>(&value)) return number_text(*v);
  return std::get<std::string>(value);
}

Scene with_parameters(const Scene& scene, const std::vector<ParameterAssignment>& assignments, InitialCheck check) {
  toml::table root = scene_table(scene);
  std::vector<Slot> s = slots(root);
  for (const ParameterAssignment& a : assignments) assign(root, s, a, scene);
  try {
    return scene_from_toml(root, scene.source, check);
  } catch (const InputError& e) {
    const std::string field = parameter_field(e.field(), root);
    std::string reason = e.reason();
    const bool assigned = std::any_of(assignments.begin(), assignments.end(), [&](const auto& a) { return a.first == field; });
    if (!assigned && !assignments.empty()) {
      std::vector<std::string> set;
      for (const auto& [path, v] : assignments) set.push_back(path + "=" + parameter_value_text(v));
      reason += " (with " + joined(set, ", ") + ")";
    }
    throw InputError(scene.source + kSetSuffix, field, reason);
  }
}

ParameterAssignment parse_assignment(std::string_view text, const std::string& source) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos) throw InputError(source, std::string(text), "expected PATH=VALUE, got no '='");
  std::string path(text.substr(0, eq));
  if (path.empty()) throw InputError(source, std::string(text), "expected PATH=VALUE, the path is empty");
  const std::string_view value = text.substr(eq + 1);
  if (is_name_parameter_path(path)) {
    if (value.empty()) throw InputError(source, path, "takes a name, got nothing");
    if (std::any_of(value.begin(), value.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F; }))
      throw InputError(source, path, "a name holds no control character");
    return {std::move(path), std::string(value)};
  }
  const std::string got = ", got '" + std::string(value) + "'";
  std::string_view digits = value;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // TOML allows a leading '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || (digits.size() < value.size() && digits.front() == '-') || ec == std::errc::invalid_argument ||
      end != digits.data() + digits.size())
    throw InputError(source, path, "must be a number" + got);
  if (ec == std::errc::result_out_of_range) throw InputError(source, path, "is beyond the range of a double" + got);
  if (!std::isfinite(v)) throw InputError(source, path, "must be finite" + got);
  return {std::move(path), v};
}

}  // namespace clunk
