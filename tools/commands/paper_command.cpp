// clunk paper: the whole study of the paper on the embedded default as the report of any scene
// (tools/report/report.hpp: report.html with inline SVG, report.md), with the paper's own values beside clunk's and
// the paper's figures (gnuplot PNG and SVG) beside report.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "clunk/studies/convergence.hpp"
#include "output/column_names.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/map_output.hpp"
#include "output/open_questions_output.hpp"
#include "io/output_dir.hpp"
#include "io/progress.hpp"
#include "output/provenance.hpp"
#include "report/report.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "output/studies_output.hpp"

namespace clunk::cli {

namespace {

struct PaperArgs {
  std::vector<std::string> set;  ///< --set on the embedded scene
  std::string out = "clunk-paper";
  bool force = false;
  int threads = 2;
};

nlohmann::json scene_provenance(const Scene& sc) { return provenance_json(sc, solver_settings_json(simulation_options(sc))); }

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

bool is_paper_scene(const Scene& sc) { return scene_to_toml(sc) == scene_to_toml(paper_scene()); }

// Section 2.3: the report's modes with the paper's targets beside them (only for the paper's own scene).
Section modal_section(const Scene& sc) {
  const PaperModes paper{{10, 50, 250, 1000, 1250}, {6, 3, 2.5, 2, 2}};
  const bool own = is_paper_scene(sc);
  Section s = modes_section(sc, own ? &paper : nullptr);
  if (own)
    s.text("Section 2.3 of the paper (clunk modes). The frequencies are the paper's targets; the damping ratios are what "
           "Fig. 2's printed coefficients give (the paper states the ratios it tuned to, which those coefficients do not reproduce).");
  return s;
}

// Section 3.3: Figs. 3, 4, 6 and the labelled points, beside the paper's (read from its figures) when `paper`.
Section sample_section(OutputDir& out, const Scene& sc, const Solution& s35, bool paper) {
  const Model& m = *sc.model;
  const AnalysisOptions an = analysis_options(sc);  // k23 and J3 on the paper's scene
  const int e = an.impacts.element, b = an.metrics.body;
  const ImpactAnalysis i35 = analyse_impacts(s35, an.impacts);
  const auto state35 = [&](double t) { return s35.state(t); };
  const auto p1 = [&](const State& s, double) { return std::vector<double>{m.twist(e, s.theta_rad)}; };
  const auto name = [&](int i) { return m.inertias()[static_cast<std::size_t>(i)].name; };
  const std::string k23 = m.element(e).name;
  std::vector<std::string> thetas, theta_columns;
  for (int i = 0; i < m.n_inertias(); ++i) thetas.push_back("theta " + name(i)), theta_columns.push_back(column::theta(name(i)));
  const Panel psi_panel{"psi " + k23 + " (rad)", {"psi " + k23}, {column::psi(k23)}, p1, 0.5 * m.element(e).clearance_rad};
  const Panel omega_panel{"theta_dot " + name(b) + " (rad/s)", {"theta_dot " + name(b)}, {column::omega(name(b))},
                          [b](const State& s, double) { return std::vector<double>{s.omega_rad_s(b)}; }};
  const Panel alpha_panel{"theta_ddot " + name(b) + " (rad/s^2)", {"theta_ddot " + name(b)}, {column::alpha(name(b))},
                          [b](const State& s, double) { return std::vector<double>{s.alpha_rad_s2(b)}; }};
  const std::string of = ", scene " + scene_label(sc);
  add_time_plot(out, "fig3", "Fig. 3: M3,5, Tm = 80 N m, dTm = -Tm" + of, state35, 0.0, 0.5, 20000,
                {{"theta (rad)", thetas, theta_columns,
                  [](const State& s, double) { return std::vector<double>(s.theta_rad.data(), s.theta_rad.data() + s.theta_rad.size()); }},
                 psi_panel, omega_panel, alpha_panel});
  add_time_plot(out, "fig4", "Fig. 4: M3,5 for 0.07 < t < 0.14 s" + of, state35, 0.07, 0.14, 14000, {psi_panel, omega_panel, alpha_panel});
  add_time_plot(out, "fig6", "Fig. 6: interfacial torque of " + k23 + of, [&](double t) { return s35.state(t); }, 0.0, 0.5, 20000,
                {{"torque " + k23 + " (N m)", {"torque " + k23}, {column::torque(k23)},
                  [&](const State&, double t) { return std::vector<double>{s35.element_torque(e, t)}; }}});
  Section s;
  s.markdown("## Sample simulation M3,5 (Section 3.3)\n\n![Fig. 3](fig3.png)\n\n![Fig. 4](fig4.png)\n\n![Fig. 6](fig6.png)\n\n");
  const auto at = [](const std::optional<double>& t) { return t ? fmt("%.9f", *t) : std::string("-"); };
  const auto label_t = [&](const std::string& l) {
    const Impact* im = i35.at(l);
    return at(im ? std::optional<double>(im->t_s) : std::nullopt);
  };
  Table t{{"point", "clunk t (s)"}, {}};
  if (paper) t.header.insert(t.header.begin() + 1, "paper (read from the figures)");
  const std::pair<const char*, const char*> read[] = {{"c first gap entry", "~0.075"}, {"d primary impact", "~0.079"},
                                                      {"e secondary impact", "~0.083"}, {"f gap entry", "~0.125"},
                                                      {"g primary impact", "~0.13"}, {"h secondary impact", "~0.133"}};
  const std::string clunk_t[] = {at(i35.t_c_s), label_t("d"), label_t("e"), at(i35.t_f_s), label_t("g"), label_t("h")};
  for (std::size_t i = 0; i < 6; ++i) {
    t.rows.push_back({read[i].first, clunk_t[i]});
    if (paper) t.rows.back().insert(t.rows.back().begin() + 1, read[i].second);
  }
  s.table(t);
  s.text(std::to_string(s35.events().size()) + " contact changes in 0.5 s: the rattle of Fig. 3.");
  return s;
}

// Section 3.4: Tables 1-2, the paper's peaks beside clunk's BDF and the exact value when `paper`.
Section convergence_section(const Scene& sc, bool paper) {
  const ConvergenceResult cv = run_convergence(sc);
  Section s;
  s.markdown("## Convergence studies (Section 3.4, Tables 1-2)\n\nM5,9 (dTm = -1.4 Tm). Exact minimum peak of theta3_ddot after "
             "the first primary impact: **" + fmt("%.3f", cv.exact_peak_rad_s2) + " rad/s^2** at t = " + fmt("%.9f", cv.exact_peak_time_s) +
             " s.\n\n");
  const auto conv_table = [&](const ConvergenceStudy& st, const std::vector<double>& printed, bool hmax) {
    s.markdown("**" + st.name + "**\n\n");
    Table t{{"s", hmax ? "hmax (s)" : "rtol", "clunk BDF", "Gamma (%)", "clunk BDF vs exact"}, {}};
    if (paper) t.header.insert(t.header.begin() + 2, {"paper", "paper vs exact"});
    for (std::size_t i = 0; i < st.rows.size(); ++i) {
      std::vector<std::string> row{std::to_string(i + 1), fmt("%.3g", hmax ? st.rows[i].hmax_s : st.rows[i].rtol),
                                   fmt("%.2f", st.rows[i].peak_rad_s2), fmt("%+.3f", st.rows[i].gamma_percent),
                                   fmt("%+.3f %%", st.rows[i].true_error_percent)};
      if (paper) row.insert(row.begin() + 2, {fmt("%g", printed[i]), fmt("%+.2f %%", 100 * (printed[i] / cv.exact_peak_rad_s2 - 1))});
      t.rows.push_back(std::move(row));
    }
    s.table(t);
  };
  conv_table(cv.study1, kPaperTable1, false);
  conv_table(cv.study2, kPaperTable2, true);
  return s;
}

Section paper_map_section(OutputDir& out, const Scene& sc, int threads) {
  MapOptions mo;
  const AnalysisOptions an = analysis_options(sc);
  mo.impacts = an.impacts;
  mo.metrics = an.metrics;
  mo.simulation = simulation_options(sc);
  mo.threads = threads;
  const MapResult map = run_map(sc, paper_map_grid(), mo);
  add_map_outputs(out, sc, map, mo, true);
  out.set_provenance(provenance_comment_lines(scene_provenance(sc)));  // add_map_outputs set the map's
  MapOptions mo1 = mo;
  mo1.impacts.min_depth_fraction = 0.01;
  const MapResult map1 = run_map(sc, paper_map_grid(), mo1);
  // Table 4 of the paper, (a) d, (b) e, (c) g, (d) h, as printed; only beside the paper's own scene.
  const std::map<std::string, std::vector<std::string>> table4{
      {"d", {"1.05", "1.06", "1.01", "0.70", "0.67", "0.67", "1.06", "1.01", "1"}},
      {"e", {"0.97", "0.83", "0.85", "0.51", "0.56", "0.56", "0.85", "0.88", "0.92"}},
      {"g", {"1.05", "1.02", "0.98", "0.59", "0.57", "0.57", "1.07", "0.98", "1"}},
      {"h", {"1.13", "0.94", "0.97", "0.54", "0.62", "0.57", "0.99", "1.1", "1.07"}}};
  const bool paper = is_paper_scene(sc);
  Section s = map_section(sc, &map, paper ? &table4 : nullptr);
  s.markdown(std::string("Section 5.1 of the paper, every rebound labelled. ") + (paper ? "Paper: D(1) for every M(j,1), D(m) elsewhere.\n\n" : "\n\n") +
             "clunk, secondary impacts e and h labelled only if at least 1 % of delta deep:\n\n" + map_markdown(map1, paper ? &table4 : nullptr) +
             "\nFig. 9 (heat maps) at d, e, g, h:\n\n![d](fig9_d.png) ![e](fig9_e.png) ![g](fig9_g.png) ![h](fig9_h.png)\n\n"
             "Fig. 10 (lines) at d, e, g, h:\n\n![d](fig10_d.png) ![e](fig10_e.png) ![g](fig10_g.png) ![h](fig10_h.png)\n\n(data in map.json, metrics.csv)\n\n");
  return s;
}

void two_clearances_section(std::ostream& rep, OutputDir& out, const Scene& paper) {
  const Scene two = two_clearances_scene();
  const Solution s2 = simulate(two);
  out.set_provenance(provenance_comment_lines(scene_provenance(two)));  // fig12.csv is this scene's
  add_time_plot(out, "fig12", "Fig. 12: two clearances, Tm = 120 N m, dTm = -1.4 Tm, scene " + scene_label(two), [&](double t) { return s2.state(t); }, 0.06, 0.2,
                20000,
                {{"psi k45 (rad)", {"psi k45"}, {column::psi(two.model->element(3).name)},
                  [&](const State& s, double) { return std::vector<double>{two.model->twist(3, s.theta_rad)}; },
                  0.5 * two.model->element(3).clearance_rad},
                 {"theta_ddot J3 (rad/s^2)", {"theta_ddot J3"}, {column::alpha(two.model->inertias()[2].name)},
                  [](const State& s, double) { return std::vector<double>{s.alpha_rad_s2(2)}; }},
                 {"theta_ddot J4 (rad/s^2)", {"theta_ddot J4"}, {column::alpha(two.model->inertias()[3].name)},
                  [](const State& s, double) { return std::vector<double>{s.alpha_rad_s2(3)}; }}});
  rep << "## Two clearances (Section 5.3)\n\n![Fig. 12](fig12.png)\n\nPaper: k23 primary 0.06978 s, secondaries 0.0727 and "
         "0.07642 s; k45 primary 0.07293 s, secondaries 0.07739 and 0.08062 s.\n\n| element | t (s) | kind | gap depth (fraction of delta) |\n|---|---|---|---|\n";
  double last_t = 0.0;
  for (int e : {1, 3}) {
    ImpactOptions io;
    io.element = e;
    const ImpactAnalysis an = analyse_impacts(s2, io);
    for (const Impact& im : an.impacts)
      if (im.t_s < 0.085) {
        rep << "| " << two.model->element(e).name << " | " << fmt("%.5f", im.t_s) << " | " << to_string(im.kind) << " | "
            << fmt("%.4f", im.depth_fraction) << " |\n";
        last_t = std::max(last_t, im.t_s);
      }
  }
  out.set_provenance(provenance_comment_lines(scene_provenance(paper)));
  ImpactOptions io23;
  const ImpactAnalysis a23 = analyse_impacts(s2, io23);
  const double td = a23.impacts.front().t_s;
  const Window wide{last_t - td + 0.002, 0.002};  // one window holding every impulse after d
  const auto q7 = [&](int body) {
    return windowed_mean_square(s2, [&](std::size_t seg, double t) { return s2.state_in(seg, t).alpha_rad_s2(body); }, td, wide);
  };
  rep << "\nOne window from d (t = " << fmt("%.5f", td) << " s) with tw1 = " << fmt("%.4f", wide.tw1_s)
      << " s (through the last impulse plus 2 ms) and tw2 = 0.002 s combines all the impulses after d: Q7(theta3_ddot) = "
      << fmt("%.4g", q7(2)) << ", Q7(theta4_ddot) = " << fmt("%.4g", q7(3)) << " rad^2/s^4.\n\n";
}

void fig13_section(std::ostream& rep, OutputDir& out, const Scene& sc, const Solution& s35, bool paper) {
  const int e = metric_element(sc);
  const std::string pts = add_phase_plane(out, s35, e, 0.07, 0.14, "fig13",
                                          "Fig. 13: relative phase plane of " + s35.model().element(e).name + " for 0.07 < t < 0.14 s, scene " +
                                              scene_label(sc));
  rep << "## Phase plane (Section 6, Fig. 13)\n\n![Fig. 13](fig13.png)\n\n```\n" << pts << "```\n\n"
      << (paper ? "As the paper finds, |psi_hat| after the secondary impact e exceeds that after the primary d.\n\n" : "");
}

void controlled_section(std::ostream& rep, OutputDir& out, const Scene& sc) {
  ControlledOptions co;
  const auto ctl = run_controlled_impacts(sc, table5_cases(), co);
  const bool paper = is_paper_table5(sc, table5_cases(), co);
  add_controlled_figures(out, sc, ctl, co, paper);
  rep << "## Controlled impacts (Section 6, Table 5)\n\nThe paper's psi_hat is measured from the far boundary: it equals clunk's "
         "psi_hat - delta/2.\n\n" << controlled_table(ctl, 0.5 * sc.model->element(co.element).clearance_rad, paper) << "\n![Fig. 15](fig15.png)\n\n![Fig. 16](fig16.png)\n";
}

// A section of Markdown written by `write` (rendered to HTML too).
template <class Write>
Section markdown_section(Write write) {
  std::ostringstream md;
  write(md);
  Section s;
  s.markdown(md.str());
  return s;
}

}  // namespace

int run_paper(const PaperArgs& a) {
  StepLog progress(progress_on_terminal());
  const Scene sc = open_scene(SceneArgs{"", a.set});
  OutputDir out(a.out, a.force);
  out.set_provenance(provenance_comment_lines(scene_provenance(sc)));
  std::vector<Section> sections;
  const bool paper = is_paper_scene(sc);  // the paper's values beside clunk's only for its own scene

  progress.step("modal analysis");
  sections.push_back(modal_section(sc));

  progress.step("sample simulation M3,5 (Figs. 3, 4, 6)");
  const Solution s35 = simulate(sc);
  sections.push_back(simulation_section(out, sc, s35));
  sections.push_back(sample_section(out, sc, s35, paper));

  progress.step("convergence studies (Tables 1-2), BDF runs");
  sections.push_back(convergence_section(sc, paper));

  progress.step("excitation map M: 45 exact simulations with every metric (Q1, Table 4, Figs. 9-10)");
  sections.push_back(paper_map_section(out, sc, a.threads));

  progress.step("two clearances (Section 5.3, Fig. 12)");
  sections.push_back(markdown_section([&](std::ostream& md) { two_clearances_section(md, out, sc); }));

  progress.step("phase plane (Fig. 13)");
  sections.push_back(markdown_section([&](std::ostream& md) { fig13_section(md, out, sc, s35, paper); }));
  sections.back().append(phase_section(out, sc, s35, std::make_pair(0.07, 0.14)));

  progress.step("controlled impacts (Table 5, Figs. 15-16)");
  sections.push_back(markdown_section([&](std::ostream& md) { controlled_section(md, out, sc); }));

  progress.step("open questions: zero-crossing phase and clearance location (doc/open-questions.md)");
  sections.push_back(markdown_section([&](std::ostream& md) { md << open_questions_section(sc, a.threads); }));

  // The embedded scene as run (Section 5.3's scene, used for Fig. 12, is embedded in clunk too; fig12.csv
  // carries its own provenance lines).
  sections.push_back(provenance_section(scene_provenance(sc)));
  add_report(out, "clunk: the paper reproduced",
             "Crowther & Singh, *Quantification of clearance-induced impulsive sources in a torsional system*, recomputed with "
             "clunk's exact solver on the embedded scene (`clunk paper`): the report of `clunk report` with the paper's values "
             "beside clunk's and the paper's figures (PNG, SVG) beside report.md; doc/paper.md discusses every difference." +
                 std::string(paper ? "" : " This scene is the embedded one changed by --set, so the paper's values are left out "
                                          "(but for Section 5.3's own scene)."),
             sections);
  progress.step("writing " + a.out + "/report.html, report.md and figures");
  out.commit();
  progress.step("done");
  std::printf("wrote %s/report.html and %s/report.md\n", a.out.c_str(), a.out.c_str());
  return 0;
}

Command register_paper(CLI::App& app) {
  auto a = std::make_shared<PaperArgs>();
  CLI::App* sub = app.add_subcommand("paper", "Reproduce the whole paper on the embedded scene: report.html and report.md, every table and figure");
  sub->add_option("--set", a->set, "Set a parameter of the embedded scene, PATH=VALUE (repeatable)");
  add_out_option(*sub, a->out, "Output directory (default clunk-paper)");
  sub->add_option("--threads", a->threads, "Threads for the map (default 2)")->check(CLI::Range(1, 256));
  add_force_flag(*sub, a->force);
  return {sub, [a] { return run_paper(*a); }};
}

}  // namespace clunk::cli
