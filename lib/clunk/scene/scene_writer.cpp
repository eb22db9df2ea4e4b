#include "clunk/scene/scene_writer.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace clunk {
namespace {

// The shortest decimal that reads back as v, always a TOML float (a '.' or an exponent), so that a large
// integral value never becomes a TOML integer beyond int64.
std::string toml_number(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// A TOML basic string: quote, backslash and control characters escaped; other characters (UTF-8) as they are.
std::string toml_string(const std::string& text) {
  std::string s = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') s += "\\\"";
    else if (c == '\\') s += "\\\\";
    else if (u < 0x20 || u == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", u);
      s += buf;
    } else s += c;
  }
  return s + "\"";
}

std::string toml_array(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) s += ", ";
    s += toml_number(v[i]);
  }
  return s + "]";
}
std::string toml_array(const std::vector<double>& v) { return toml_array(v.data(), v.size()); }

}  // namespace

std::string scene_to_toml(const Scene& sc) {
  const Model& m = *sc.model;
  const auto inertia_name = [&](int i) { return m.inertias()[static_cast<std::size_t>(i)].name; };
  std::ostringstream o;
  if (!sc.name.empty()) o << "name = " << toml_string(sc.name) << '\n';
  if (!sc.reference.empty()) o << "reference = " << toml_string(sc.reference) << '\n';
  for (const Inertia& in : m.inertias())
    o << "\n[[inertia]]\nname = " << toml_string(in.name) << "\nJ = " << toml_number(in.J_kg_m2) << '\n';
  for (const Element& e : m.elements()) {
    o << "\n[[element]]\nname = " << toml_string(e.name);
    if (e.twist.empty()) {
      o << "\nfrom = " << toml_string(inertia_name(e.a))
        << "\nto = " << toml_string(e.b == kGround ? std::string("ground") : inertia_name(e.b));
      if (e.ratio != 1.0) o << "\nratio = " << toml_number(e.ratio);
    } else {
      o << "\ntwist = [";
      for (std::size_t j = 0; j < e.twist.size(); ++j)
        o << (j ? ", " : "") << "{ inertia = " << toml_string(inertia_name(e.twist[j].inertia))
          << ", gain = " << toml_number(e.twist[j].gain) << " }";
      o << "]";
    }
    if (e.curve) {
      o << "\ncurve = { twist = " << toml_array(e.curve->twist_rad) << ", torque = " << toml_array(e.curve->torque_N_m);
      if (!e.curve->damping_N_m_s_per_rad.empty()) o << ", damping = " << toml_array(e.curve->damping_N_m_s_per_rad);
      o << " }\nc = " << toml_number(e.c_N_m_s_per_rad);
    } else {
      o << "\nk = " << toml_number(e.k_N_m_per_rad) << "\nc = " << toml_number(e.c_N_m_s_per_rad)
        << "\nclearance = " << toml_number(e.clearance_rad);
    }
    o << "\ndamper_in_gap = " << (e.damper_in_gap ? "true" : "false");
    if (e.has_friction()) o << "\nfriction = " << toml_number(e.friction_N_m);
    o << '\n';
  }
  const std::vector<TorqueChannel>& channels = sc.excitation.channels();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    std::optional<RampParameters> ramp;
    if (sc.excitation_ramps.size() == channels.size()) ramp = sc.excitation_ramps[i];
    else if (channels.size() == 1) ramp = sc.ramp;
    o << "\n[[excitation]]\n";
    if (sc.excitation_files.size() == channels.size() && sc.excitation_files[i]) {
      const TorqueFileParameters& f = *sc.excitation_files[i];
      o << "type = \"file\"\ninertia = " << toml_string(inertia_name(f.inertia)) << "\nfile = " << toml_string(f.file)
        << "\ntime = " << toml_string(f.time_column) << "\ncolumn = " << toml_string(f.torque_column)
        << "\nscale = " << toml_number(f.scale) << "\noffset = " << toml_number(f.offset_N_m)
        << "\ninterpolation = " << (f.previous ? "\"previous\"" : "\"linear\"") << "\nsha256 = " << toml_string(f.sha256) << '\n';
    } else if (ramp) {
      o << "type = \"ramp\"\ninertia = " << toml_string(inertia_name(ramp->inertia)) << "\nTm = " << toml_number(ramp->Tm_N_m)
        << "\ndTm = " << toml_number(ramp->dTm_N_m) << "\nta = " << toml_number(ramp->ta_s) << "\ntb = " << toml_number(ramp->tb_s) << '\n';
    } else {
      std::vector<double> t, q;
      for (const Breakpoint& b : channels[i].points) t.push_back(b.t_s), q.push_back(b.torque_N_m);
      o << "type = \"table\"\ninertia = " << toml_string(inertia_name(channels[i].inertia)) << "\nt = " << toml_array(t)
        << "\ntorque = " << toml_array(q) << '\n';
    }
  }
  if (sc.static_initial) {
    o << "\n[initial]\ntype = \"static\"\n";
  } else if (sc.steady_initial) {
    o << "\n[initial]\ntype = \"steady\"\n";
    if (sc.initial_speed)
      o << "speed = " << toml_number(sc.initial_speed->speed_rad_s) << "\nspeed_inertia = " << toml_string(inertia_name(sc.initial_speed->inertia)) << '\n';
  } else {
    o << "\n[initial]\ntype = \"given\"\ntheta = " << toml_array(sc.theta0_rad.data(), static_cast<std::size_t>(sc.theta0_rad.size()))
      << "\nomega = " << toml_array(sc.omega0_rad_s.data(), static_cast<std::size_t>(sc.omega0_rad_s.size())) << '\n';
  }
  o << "\n[time]\nt_begin = " << toml_number(sc.t_begin_s) << "\nt_end = " << toml_number(sc.t_end_s) << '\n';
  o << "\n[metrics]\n";
  if (sc.metrics.element) o << "element = " << toml_string(m.element(*sc.metrics.element).name) << '\n';
  if (sc.metrics.body) o << "body = " << toml_string(inertia_name(*sc.metrics.body)) << '\n';
  o << "tw1 = " << toml_number(sc.metrics.tw1_s) << "\ntw2 = " << toml_number(sc.metrics.tw2_s)
    << "\nmin_depth = " << toml_number(sc.metrics.min_depth_fraction) << '\n';
  if (sc.vehicle)
    o << "\n[vehicle]\nbody = " << toml_string(inertia_name(sc.vehicle->body))
      << "\nwheel_radius = " << toml_number(sc.vehicle->wheel_radius_m) << '\n';
  if (!sc.map_Tm_N_m.empty()) o << "\n[map]\nTm = " << toml_array(sc.map_Tm_N_m) << "\nratio = " << toml_array(sc.map_ratios) << '\n';
  return o.str();
}

}  // namespace clunk
