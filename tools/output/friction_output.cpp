#include "output/friction_output.hpp"

#include <cstdio>
#include <sstream>

#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"
#include "output/provenance.hpp"

namespace clunk::cli {
namespace {

std::string num(double v) { return shortest_number_text(v); }

// The CSV and .dat value of an optional metric: empty / NaN when the case has no primary impact.
template <class F>
std::string metric(const FrictionCase& c, F f, const char* missing) {
  return c.metrics ? num(f(*c.metrics)) : std::string(missing);
}

}  // namespace

nlohmann::json friction_study_json(const FrictionStudy& s, const nlohmann::json& provenance) {
  nlohmann::json j{{"provenance", provenance},          {"element", s.element}, {"metrics_element", s.metrics_element},
                   {"body", s.body},                    {"lock_torque_N_m", s.lock_torque_N_m}};
  j["cases"] = nlohmann::json::array();
  for (const FrictionCase& c : s.cases) {
    nlohmann::json cj{{"friction_N_m", c.friction_N_m}, {"Q1", c.Q1},           {"events", c.events},
                      {"breakaways", c.breakaways},     {"breakaways_before_d", c.breakaways_before_d}, {"sticks", c.sticks},   {"friction_work_J", c.friction_work_J}};
    if (c.d) cj["t_d_s"] = c.d->t_s;
    if (c.metrics)
      cj["d"] = {{"Q2_J", c.metrics->Q2},          {"Q3_rad_s2", c.metrics->Q3}, {"Q4_rad_s", c.metrics->Q4},
                 {"Q5_N_m", c.metrics->Q5},        {"Q6_rad_s2", c.metrics->Q6}, {"Q7_rad2_s4", c.metrics->Q7},
                 {"Q7star_rad_s2", c.metrics->Q7star}};
    j["cases"].push_back(std::move(cj));
  }
  return j;
}

std::string friction_study_text(const FrictionStudy& s) {
  std::ostringstream o;
  o << "friction study: element " << s.element << ", first impact d of " << s.metrics_element << ", body " << s.body
    << "\nlocked for the whole run it holds up to " << shortest_number_text(s.lock_torque_N_m) << " N m (a larger T_f never slips)\n"
    << "   T_f (N m)  breakaways  sticks  friction work (J)   t_d (s)     Q4 (rad/s)   Q6 (rad/s^2)   Q7* (rad/s^2)\n";
  for (const FrictionCase& c : s.cases) {
    char line[200];
    if (c.metrics)
      std::snprintf(line, sizeof line, "%12.4g %11zu %7zu %18.6g %9.5f %14.6g %14.6g %15.6g\n", c.friction_N_m, c.breakaways,
                    c.sticks, c.friction_work_J, c.d->t_s, c.metrics->Q4, c.metrics->Q6, c.metrics->Q7star);
    else
      std::snprintf(line, sizeof line, "%12.4g %11zu %7zu %18.6g   (no primary impact: %s)\n", c.friction_N_m, c.breakaways,
                    c.sticks, c.friction_work_J, c.Q1.c_str());
    o << line;
  }
  return o.str();
}

void add_friction_study_outputs(OutputDir& out, const FrictionStudy& s, const nlohmann::json& provenance, bool plots) {
  out.add("friction.json", json_text(friction_study_json(s, provenance), 1) + "\n");
  std::ostringstream csv, dat;
  csv << provenance_comment_lines(provenance)
      << "friction_" << s.element << "_N_m,Q1,events,breakaways,breakaways_before_d,sticks,friction_work_J,t_d_s,Q2_d_J,Q3_d_rad_s2,Q4_d_rad_s,"
      << "Q5_d_N_m,Q6_d_rad_s2,Q7_d_rad2_s4,Q7star_d_rad_s2\n";
  dat << "# T_f_N_m Q4_d_rad_s Q6_d_rad_s2 Q7star_d_rad_s2 breakaways breakaways_before_d (NaN: no primary impact)\n";
  for (const FrictionCase& c : s.cases) {
    csv << num(c.friction_N_m) << ',' << c.Q1 << ',' << c.events << ',' << c.breakaways << ',' << c.breakaways_before_d << ',' << c.sticks << ','
        << num(c.friction_work_J) << ',' << (c.d ? num(c.d->t_s) : "") << ',' << metric(c, [](auto& m) { return m.Q2; }, "") << ','
        << metric(c, [](auto& m) { return m.Q3; }, "") << ',' << metric(c, [](auto& m) { return m.Q4; }, "") << ','
        << metric(c, [](auto& m) { return m.Q5; }, "") << ',' << metric(c, [](auto& m) { return m.Q6; }, "") << ','
        << metric(c, [](auto& m) { return m.Q7; }, "") << ',' << metric(c, [](auto& m) { return m.Q7star; }, "") << '\n';
    dat << num(c.friction_N_m) << ' ' << metric(c, [](auto& m) { return m.Q4; }, "NaN") << ' '
        << metric(c, [](auto& m) { return m.Q6; }, "NaN") << ' ' << metric(c, [](auto& m) { return m.Q7star; }, "NaN") << ' '
        << c.breakaways << ' ' << c.breakaways_before_d << '\n';
  }
  out.add("friction.csv", csv.str());
  out.add("friction.dat", dat.str());
  if (!plots) return;
  char lock_text[32];
  std::snprintf(lock_text, sizeof lock_text, "%.4g", s.lock_torque_N_m);
  const std::string lock = num(s.lock_torque_N_m);
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream gp;
    gp << "set terminal " << (ext == "png" ? "pngcairo" : "svg") << " size 1100,1100 font 'DejaVu Sans,10'\nset output 'friction."
       << ext << "'\nset datafile missing 'NaN'\nset multiplot layout 4,1 title "
       << gnuplot_string("First impact d of " + s.metrics_element + " against the friction T_f of " + s.element + " (body " +
                         s.body + "); dashed: the torque the locked " + s.element + " holds, " + lock_text + " N m")
       << " noenhanced\nset lmargin 12\nset rmargin 10\nset grid\nunset key\nset xlabel 'T_f (N m)'\nset xrange [0:*]\n"
       << "set arrow 1 from " << lock << ", graph 0 to " << lock << ", graph 1 nohead dt 2 lc rgb '#808080'\n"
       << "set ylabel 'Q4 (rad/s)'\nplot 'friction.dat' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#4060c0'\n"
       << "set ylabel 'Q6 (rad/s^2)'\nplot 'friction.dat' using 1:3 with linespoints pt 7 ps 0.6 lc rgb '#c03030'\n"
       << "set ylabel 'Q7* (rad/s^2)'\nplot 'friction.dat' using 1:4 with linespoints pt 7 ps 0.6 lc rgb '#40a060'\n"
       << "set ylabel 'breakaways in the whole run'\nset yrange [0:*]\nset y2label 'breakaways before d'\nset y2range [0:4]\n"
       << "set y2tics 0,1,4\nset ytics nomirror\nset key top right\nplot 'friction.dat' using 1:5 with linespoints pt 7 ps 0.6 "
       << "lc rgb '#606060' title 'in the whole run (left axis)', '' using 1:6 axes x1y2 with linespoints pt 5 ps 0.6 "
       << "lc rgb '#c08020' title 'before d (right axis)'\n"
       << "unset multiplot\n";
    out.add("friction_" + ext + ".gp", gp.str());
    out.gnuplot("friction_" + ext + ".gp", {"friction." + ext});
  }
}

}  // namespace clunk::cli
