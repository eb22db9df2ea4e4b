// clunk signal: windowed mean-square (Q7) and peak metrics of a sampled signal (Section 5.2).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clunk/util/read_file.hpp"
#include "clunk/util/sha256.hpp"
#include "output/provenance.hpp"
#include "clunk/errors.hpp"
#include "clunk/metrics/sampled_signal.hpp"
#include "clunk/util/json_text.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"

namespace clunk::cli {
namespace {
struct SignalArgs {
  std::string file, time = "t_s", column, impacts = "auto";
  double tw1 = 0.002, tw2 = 0.002, threshold = 0.3;
  bool json = false;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

int run_signal(const SignalArgs& a) {
  needs_flag(*a.app, "--threshold", a.impacts == "auto", "--impacts", "applies only with --impacts auto (the detection threshold)");
  const std::vector<double> given = a.impacts == "auto" ? std::vector<double>{} : strict_number_list("--impacts", a.impacts);
  const SampledSignal s = read_signal_csv(a.file, a.time, a.column);
  const Window w{a.tw1, a.tw2};
  std::string err;
  if (!w.IsValid(&err)) throw InputError("--tw1/--tw2", "window", err);
  std::vector<double> tps;
  if (a.impacts == "auto") {
    if (!(a.threshold > 0.0 && a.threshold <= 1.0)) throw InputError("--threshold", "threshold", "must be within (0, 1]");
    tps = detect_impacts(s, w, a.threshold);
  } else {
    tps = given;
  }
  std::vector<SampledMetrics> rows;
  for (double tp : tps) {
    if (tp + w.tw1_s + w.tw2_s > s.t_s.back() && a.impacts == "auto") continue;  // a window cut by the record's end
    rows.push_back(sampled_metrics(s, tp, w, a.file));
  }
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const SampledMetrics& m : rows)
      j.push_back({{"t_s", m.t_p_s}, {"Q7_signal2", m.Q7}, {"Q7star_signal", m.Q7star}, {"peak_to_peak_signal", m.peak_to_peak},
                  {"rise_signal", m.rise}, {"samples", m.samples}});
    nlohmann::json prov = provenance_json({{"analysis", "sampled signal (trapezoidal windowed mean square)"}});
    prov["input_file"] = a.file;
    if (const auto text = read_whole_file(a.file)) prov["input_sha256"] = sha256_hex(*text);
    std::cout << json_text(nlohmann::json{{"provenance", prov}, {"file", a.file}, {"column", a.column}, {"tw1_s", a.tw1}, {"tw2_s", a.tw2}, {"impacts", j}}, 2) << '\n';
    return 0;
  }
  std::printf("clunk signal: %s, column %s, %zu samples, window tw1 = %g s, tw2 = %g s\n", a.file.c_str(), a.column.c_str(),
              s.t_s.size(), a.tw1, a.tw2);
  std::printf("%14s %14s %12s %14s %14s %8s\n", "t_p (s)", "Q7", "Q7*", "peak-to-peak", "rise", "samples");
  for (const SampledMetrics& m : rows)
    std::printf("%14.6f %14.6g %12.6g %14.6g %14.6g %8zu\n", m.t_p_s, m.Q7, m.Q7star, m.peak_to_peak, m.rise, m.samples);
  return 0;
}
}  // namespace

Command register_signal(CLI::App& app) {
  auto a = std::make_shared<SignalArgs>();
  CLI::App* sub = app.add_subcommand("signal", "Windowed mean-square (Q7) and peak metrics of a sampled signal (Section 5.2)");
  a->app = sub;
  sub->add_option("file", a->file, "CSV file with a header line (e.g. from clunk simulate --csv)")->required()->check(CLI::ExistingFile);
  sub->add_option("--time", a->time, "Time column (default t_s)");
  sub->add_option("--column", a->column, "Signal column")->required();
  sub->add_option("--impacts", a->impacts, "auto, or impact times t1,t2,... (s)");
  sub->add_option("--tw1", a->tw1, "Window step length (s), default 0.002")->check(positive_number());
  sub->add_option("--tw2", a->tw2, "Window decay length (s), default 0.002")->check(positive_number());
  sub->add_option("--threshold", a->threshold, "Auto detection: fraction of max |v| (default 0.3)")
      ->check(number_check("within (0, 1]", [](double v) { return v > 0.0 && v <= 1.0; }));
  add_json_flag(*sub, a->json);
  return {sub, [a] { return run_signal(*a); }};
}

}  // namespace clunk::cli
