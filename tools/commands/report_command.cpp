// clunk report: a self-contained report of any scene (tools/report/report.hpp: its sections and renderings).
#include <cstdio>
#include <memory>
#include <optional>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/simulation.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/markdown_text.hpp"
#include "io/output_dir.hpp"
#include "output/provenance.hpp"
#include "report/report.hpp"

namespace clunk::cli {
namespace {

struct ReportArgs {
  SceneArgs scene;
  std::string out;
  bool force = false;
  int threads = 2;
  CapArgs caps;
};

int run_report(const ReportArgs& a) {
  const Scene sc = open_scene(a.scene);
  const SimulationOptions so = with_caps(simulation_options(sc), a.caps);
  const nlohmann::json prov = provenance_json(sc, solver_settings_json(so));
  OutputDir out(a.out, a.force);
  out.set_provenance(provenance_comment_lines(prov));
  std::vector<Section> sections{modes_section(sc, nullptr, so.max_decomposition_bytes)};
  std::size_t run_holds_bytes = 0;  // the decompositions one run of the scene holds (its distinct configurations)
  {  // the run's decompositions are released before the map's runs hold theirs
    const Solution sol = simulate(sc.model, sc.excitation, sc.initial_state(), so);
    run_holds_bytes = sol.summary().solution_decomposition_bytes;
    sections.push_back(simulation_section(out, sc, sol));
    sections.push_back(phase_section(out, sc, sol));
  }
  std::optional<MapResult> map;
  std::string map_left_out;
  if (map_applies(sc)) {
    // Each map thread holds one run's decompositions at a time, besides the shared cache: a model whose
    // runs hold more than the decomposition cap between them is left out, with the reason, rather than
    // run for many minutes in memory beyond the cap.
    const double held = static_cast<double>(run_holds_bytes) * a.threads;
    if (held > static_cast<double>(so.max_decomposition_bytes)) {
      map_left_out = "Left out: one run of this scene holds " + std::to_string(run_holds_bytes) +
                     " bytes of decompositions, and the map's " + std::to_string(a.threads) +
                     " thread(s) would hold more than the decomposition cap of " + std::to_string(so.max_decomposition_bytes) +
                     " bytes (--max-decomposition-bytes); `clunk map` runs it alone.";
    } else {
      MapOptions mo = report_map_options(sc, a.threads);
      mo.simulation = so;
      map = run_map(sc, sc.map_Tm_N_m.empty() ? paper_map_grid() : MapGrid{sc.map_Tm_N_m, sc.map_ratios}, mo);
    }
  }
  sections.push_back(map_section(sc, map ? &*map : nullptr, nullptr, map_left_out));
  sections.push_back(provenance_section(prov));
  add_report(out, "clunk report: scene " + (sc.name.empty() ? sc.source : sc.name),
             "Scene `" + md_code(sc.source) + "`" + (sc.reference.empty() ? "" : " (" + md_escape(sc.reference) + ")") + ".", sections);
  out.commit();
  std::printf("wrote %s/report.html and %s/report.md\n", a.out.c_str(), a.out.c_str());
  return 0;
}

}  // namespace

Command register_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* sub = app.add_subcommand("report", "A self-contained report of any scene: report.html (inline SVG) and report.md");
  add_scene_options(*sub, a->scene);
  add_out_option(*sub, a->out, "Output directory for report.html, report.md and the SVG figures")->required();
  sub->add_option("--threads", a->threads, "Threads for the map (default 2)")->check(CLI::Range(1, 256));
  add_force_flag(*sub, a->force);
  add_cap_options(*sub, a->caps);
  return {sub, [a] { return run_report(*a); }};
}

}  // namespace clunk::cli
