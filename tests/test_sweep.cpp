// clunk sweep (lib/clunk/sweeps): designs, per-case rows against independent single runs, determinism over
// threads, shards merged, resume after an interruption, table formats read back, bad input.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>
#include <set>

#include "clunk/errors.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/sha256.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {

// The paper scene over 0.2 s (the first primary impacts d, e, g, h all happen before 0.15 s).
Scene short_scene() { return with_parameters(paper_scene(), {{"time.t_end", 0.2}}); }

std::size_t col(const SweepTable& t, const std::string& name) {
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i].name == name) return i;
  FAIL("no column " << name);
  return 0;
}

double real(const Cell& c) { return std::holds_alternative<double>(c) ? std::get<double>(c) : std::nan(""); }

Design clearance_design() {
  return grid_design({parse_grid_axis("element.k23.clearance=0.0004:0.0012:5", "--grid")});
}

}  // namespace

TEST_CASE("sweep: grid axes, grid order and case values") {
  const GridAxis a = parse_grid_axis("element.k23.clearance=0.0004:0.0012:3", "--grid");
  CHECK(a.path == "element.k23.clearance");
  CHECK(a.values == std::vector<double>{0.0004, 0.0008, 0.0012});
  const GridAxis b = parse_grid_axis("excitation.0.Tm=40,60", "--grid");
  CHECK(b.values == std::vector<double>{40.0, 60.0});
  const Design d = grid_design({a, b});
  REQUIRE(d.size() == 6);
  CHECK(d.paths == std::vector<std::string>{"element.k23.clearance", "excitation.0.Tm"});
  CHECK(d.cases[0] == std::vector<double>{0.0004, 40.0});  // the first axis varies slowest
  CHECK(d.cases[1] == std::vector<double>{0.0004, 60.0});
  CHECK(d.cases[5] == std::vector<double>{0.0012, 60.0});
}

TEST_CASE("sweep: Latin hypercube has one sample per stratum in every dimension and is reproducible") {
  const std::vector<SampleRange> r{parse_sample_range("element.k23.clearance=0.0004:0.0012", "--lhs"),
                                   parse_sample_range("excitation.0.Tm=40:120", "--lhs")};
  const std::size_t n = 50;
  const Design d = lhs_design(r, n, 7);
  REQUIRE(d.size() == n);
  for (std::size_t p = 0; p < 2; ++p) {
    std::set<long> strata;
    for (const auto& c : d.cases) {
      const double u = (c[p] - r[p].lo) / (r[p].hi - r[p].lo);
      CHECK(u >= 0.0);
      CHECK(u < 1.0);
      strata.insert(static_cast<long>(std::floor(u * static_cast<double>(n))));
    }
    CHECK(strata.size() == n);
  }
  CHECK(lhs_design(r, n, 7).cases == d.cases);
  CHECK(lhs_design(r, n, 8).cases != d.cases);
  const Design u = random_design(r, 20, 7);
  for (const auto& c : u.cases) {
    CHECK(c[0] >= 0.0004);
    CHECK(c[0] < 0.0012);
  }
}

TEST_CASE("sweep: the first case of LHS seed 1 is the documented value (std::mt19937_64, own uniforms)") {
  // doc/sweeps.md: permutation by Fisher-Yates with rejection, then u = (x >> 11) 2^-53 per sample.
  std::mt19937_64 g(1);
  const std::uint64_t m = 2;
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % m;
  std::uint64_t x;
  do x = g(); while (x >= limit);
  std::vector<std::size_t> perm{0, 1};
  std::swap(perm[1], perm[x % m]);
  const double u0 = static_cast<double>(g() >> 11) * 0x1.0p-53;
  const Design d = lhs_design({{"metrics.tw1", 0.0, 1.0}}, 2, 1);
  CHECK(d.cases[0][0] == (static_cast<double>(perm[0]) + u0) / 2.0);
}

TEST_CASE("sweep over element.k23.clearance equals with_parameters + simulate case by case") {
  const Scene sc = short_scene();
  const Design d = clearance_design();
  const SweepTable t = run_sweep(sc, d, {});
  REQUIRE(t.rows.size() == d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Row& r = t.rows[i];
    CAPTURE(i);
    CHECK(std::get<std::int64_t>(r[0]) == static_cast<std::int64_t>(i));
    CHECK(std::holds_alternative<std::monostate>(r[col(t, "error")]));
    const Scene one = with_parameters(sc, {{"element.k23.clearance", d.cases[i][0]}});
    const Solution sol = test::run_scene(one);
    CHECK(std::get<std::int64_t>(r[col(t, "events")]) == static_cast<std::int64_t>(sol.events().size()));
    ImpactOptions io;
    io.element = 1;
    const ImpactAnalysis a = analyse_impacts(sol, io);
    CHECK(std::get<std::string>(r[col(t, "Q1")]) == a.Q1);
    REQUIRE(a.d);
    const Impact& d_im = a.impacts[*a.d];
    CHECK(real(r[col(t, "t_d_s")]) == d_im.t_s);
    MetricOptions mo;  // element k23, body J3, tw1 = tw2 = 2 ms: the scene's defaults
    const ImpactMetrics m = impact_metrics(sol, d_im, contact_end(sol, d_im, 1), mo);
    CHECK(real(r[col(t, "Q4_d_rad_s")]) == m.Q4);
    CHECK(real(r[col(t, "Q7star_d_rad_s2")]) == m.Q7star);
    CHECK(real(r[col(t, "dissipated_J")]) == energy_balance(sol).dissipated_J);
    CHECK(std::get<std::int64_t>(r[col(t, "segments")]) == static_cast<std::int64_t>(sol.summary().segments));
    // Peak |theta_ddot| of any body: no sample of the solution exceeds it, and a dense sampling gets close.
    double sampled = 0.0;
    for (int k = 0; k <= 20000; ++k) {
      const State s = sol.state(sol.t_begin() + (sol.t_end() - sol.t_begin()) * k / 20000.0);
      sampled = std::max(sampled, s.alpha_rad_s2.cwiseAbs().maxCoeff());
    }
    const double peak = real(r[col(t, "peak_alpha_rad_s2")]);
    CHECK(peak >= sampled * (1 - 1e-12));
    CHECK(peak <= sampled * 1.05);
  }
  // a larger clearance: more rattling (events), as in the paper's Fig. 6
  CHECK(std::get<std::int64_t>(t.rows[4][col(t, "events")]) > std::get<std::int64_t>(t.rows[0][col(t, "events")]));
}

TEST_CASE("sweep: same bytes for any thread count, and shards merged equal one run") {
  const Scene sc = short_scene();
  const Design d = clearance_design();
  const std::string one = format_table(run_sweep(sc, d, {}), "csv");
  SweepOptions o;
  o.threads = 3;
  CHECK(format_table(run_sweep(sc, d, o), "csv") == one);
  std::vector<SweepTable> shards;
  std::vector<std::string> names;
  for (std::size_t s : {2, 0, 1}) {  // any order
    SweepOptions so;
    so.shard = {s, 3};
    so.threads = 2;
    shards.push_back(run_sweep(sc, d, so));
    names.push_back("shard" + std::to_string(s));
    for (const Row& r : shards.back().rows) CHECK(std::get<std::int64_t>(r[0]) % 3 == static_cast<std::int64_t>(s));
  }
  CHECK(format_table(merge_tables(shards, names), "csv") == one);
  // through the text formats too
  std::vector<SweepTable> read;
  for (const SweepTable& s : shards) read.push_back(parse_table(format_table(s, "jsonl"), "jsonl", "shard.jsonl"));
  CHECK(format_table(merge_tables(read, names), "csv") == one);
  // a missing shard, a duplicated one
  CHECK_THROWS_AS(merge_tables({shards[0], shards[1]}, {"a", "b"}), InputError);
  CHECK_THROWS_AS(merge_tables({shards[0], shards[1], shards[2], shards[0]}, {"a", "b", "c", "d"}), InputError);
}

TEST_CASE("sweep: an interrupted sweep resumed from its journal equals one run") {
  const Scene sc = short_scene();
  const Design d = clearance_design();
  const SweepTable full = run_sweep(sc, d, {});
  const std::string fp = sweep_fingerprint(sc, d, {});
  std::string journal = journal_header(fp);
  std::size_t computed = 0;
  SweepOptions first;
  first.threads = 2;
  first.on_row = [&](std::size_t i, const Row& r) {
    if (computed == 2) throw std::runtime_error("interrupted");  // the process dies here
    journal += journal_line(fp, i, r);
    ++computed;
  };
  CHECK_THROWS_AS(run_sweep(sc, d, first), std::runtime_error);
  journal += "{\"case\": 4, \"row\": [4, 0.00";  // a line torn by the kill
  std::size_t valid = 0;
  SweepOptions again;
  again.done = parse_journal(journal, sweep_columns(d), fp, "journal", &valid);
  CHECK(again.done.size() == 2);
  CHECK(valid == journal.find("{\"case\": 4"));
  std::size_t recomputed = 0;
  again.on_row = [&](std::size_t i, const Row&) {
    CHECK(!again.done.count(i));  // a finished case is never recomputed
    ++recomputed;
  };
  const SweepTable resumed = run_sweep(sc, d, again);
  CHECK(recomputed == 3);
  for (const char* f : {"csv", "jsonl"}) CHECK(format_table(resumed, f) == format_table(full, f));
  // max_new_cases stops early; a journal of another sweep is refused
  SweepOptions limited;
  limited.max_new_cases = 2;
  CHECK(run_sweep(sc, d, limited).rows.size() == 2);
  CHECK_THROWS_AS(parse_journal(journal, sweep_columns(d), sweep_fingerprint(sc, d, {1, 2}), "journal"), InputError);
}

TEST_CASE("sweep: tables read back (CSV, JSON lines, HDF5) give the same table") {
  const Scene sc = short_scene();
  Design d = clearance_design();
  d.cases.resize(2);
  SweepTable t = run_sweep(sc, d, {});
  t.rows[1][col(t, "error")] = std::string("an error, with \"quotes\"\nand a line break");
  for (const char* f : {"csv", "jsonl"}) {
    CAPTURE(f);
    const std::string bytes = format_table(t, f);
    CHECK(format_table(parse_table(bytes, f, "t"), f) == bytes);
  }
  if (have_hdf5()) {
    const std::string image = format_table(t, "hdf5");
    CHECK(format_table(t, "hdf5") == image);  // deterministic bytes
    const SweepTable back = hdf5_table_read(image, "t.h5");
    REQUIRE(back.rows.size() == 2);
    CHECK(format_table(back, "csv") == format_table(t, "csv"));
    CHECK(real(back.rows[0][col(back, "t_d_s")]) == real(t.rows[0][col(t, "t_d_s")]));
    CHECK(std::get<std::string>(back.rows[0][col(back, "Q1")]) == std::get<std::string>(t.rows[0][col(t, "Q1")]));
  }
}

TEST_CASE("sweep: a case the scene refuses in combination gets its error in its row and the sweep goes on") {
  const Scene sc = short_scene();
  // ta = 0.06 and tb = 0.05 are each valid alone (with tb = 0.075, ta = 0.025), not together
  const Design d = parse_design_csv("excitation.0.ta,excitation.0.tb\n0.025,0.075\n0.06,0.05\n0.02,0.07\n", "cases.csv");
  const SweepTable t = run_sweep(sc, d, {});
  REQUIRE(t.rows.size() == 3);
  CHECK(std::holds_alternative<std::monostate>(t.rows[0][col(t, "error")]));
  const std::string err = std::get<std::string>(t.rows[1][col(t, "error")]);
  CHECK(err.find("excitation.0.tb") != std::string::npos);
  CHECK(std::holds_alternative<std::monostate>(t.rows[1][col(t, "events")]));
  CHECK(std::holds_alternative<std::monostate>(t.rows[2][col(t, "error")]));
  CHECK(std::get<std::int64_t>(t.rows[2][col(t, "events")]) > 0);
}

TEST_CASE("sweep: bad input is an InputError naming the flag or file, the field and the reason") {
  const Scene sc = short_scene();
  const auto field_of = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.source() + ": " + e.field();
    }
    return "no error";
  };
  CHECK(field_of([&] { validate_design(sc, grid_design({parse_grid_axis("element.k99.clearance=1e-3", "--grid")}), "--grid"); }) ==
        "--grid: element.k99.clearance");
  CHECK(field_of([&] { validate_design(sc, grid_design({parse_grid_axis("element.k23.clearance=-1e-3,1e-3", "--grid")}), "--grid"); }) ==
        "--grid: element.k23.clearance");
  CHECK(field_of([] { parse_grid_axis("element.k23.clearance=1e-3:2", "--grid"); }) == "--grid: element.k23.clearance=1e-3:2");
  CHECK(field_of([] { parse_grid_axis("element.k23.clearance=1e-3:2e-3:0", "--grid"); }) == "--grid: element.k23.clearance (n)");
  CHECK(field_of([] { parse_grid_axis("element.k23.clearance=1e-3,x", "--grid"); }) == "--grid: element.k23.clearance");
  CHECK(field_of([] { parse_sample_range("element.k23.clearance=2e-3:1e-3", "--lhs"); }) == "--lhs: element.k23.clearance");
  CHECK(field_of([] { parse_shard("3/2", "--shard"); }) == "--shard: 3/2");
  CHECK(field_of([] { parse_shard("1/0", "--shard"); }) == "--shard: 1/0");
  CHECK(field_of([] { parse_shard("a/2", "--shard"); }) == "--shard: a/2");
  CHECK(parse_shard("2/3", "--shard").index == 2);
  CHECK(field_of([] { parse_design_csv("element.k23.clearance\n1e-3,2\n", "c.csv"); }) == "c.csv: line 2");
  CHECK(field_of([] { parse_design_csv("element.k23.clearance\n", "c.csv"); }) == "c.csv: cases");
  CHECK(field_of([] { random_design({{"metrics.tw1", 0.0, 1.0}}, 0, 1); }) == "--samples: 0");
}

TEST_CASE("sweep: the provenance is written ahead of the rows, read back, and checked by merge") {
  const Scene sc = short_scene();
  Design d = clearance_design();
  d.cases.resize(2);
  SweepTable t = run_sweep(sc, d, {});
  const std::string no_provenance = format_table(t, "csv");
  const std::string rows_only = no_provenance.substr(no_provenance.find("case,"));
  t.provenance = R"({"clunk_version":"0.1.0","command_line":["clunk","sweep","--threads","2"],"git_commit":"abc",)"
                 R"("scene_sha256":"00ff","scene_source":"a \"quoted\" name.toml","scene_toml":"name = \"x\"\n[time]\nt_end = 0.2\n",)"
                 R"("solver":{"solver":"exact","t_end_s":0.2}})";
  const std::string csv = format_table(t, "csv");
  CHECK(csv.starts_with("# clunk_version: 0.1.0\n# git_commit: abc\n# command_line: [\"clunk\",\"sweep\",\"--threads\",\"2\"]\n"
                        "# scene_source: \"a \\\"quoted\\\" name.toml\"\n# scene_sha256: 00ff\n"
                        "# solver: {\"solver\":\"exact\",\"t_end_s\":0.2}\n# scene_toml| name = \"x\"\n# scene_toml| [time]\n"
                        "# scene_toml| t_end = 0.2\n# sweep: {\"design_sha256\":\""));
  CHECK(csv.substr(csv.find("case,")) == rows_only);  // the rows do not change
  for (const char* f : {"csv", "jsonl", "hdf5"}) {
    if (std::string(f) == "hdf5" && !have_hdf5()) continue;
    CAPTURE(f);
    const SweepTable back = parse_table(format_table(t, f), f, "t");
    CHECK(nlohmann::json::parse(back.provenance) == nlohmann::json::parse(t.provenance));
    CHECK(format_table(back, "csv") == csv);
  }
  // a line ahead of the header that is no provenance line is an error naming it
  CHECK_THROWS_WITH_AS(parse_table("# note: hello\n" + rows_only, "csv", "t.csv"),
                       doctest::Contains("t.csv: line 1: is not a provenance line"), InputError);
  // merge: shards that differ only in the command line are one sweep; the result has no command line
  SweepOptions s0, s1;
  s0.shard = {0, 2};
  s1.shard = {1, 2};
  SweepTable a = run_sweep(sc, d, s0), b = run_sweep(sc, d, s1);
  a.provenance = t.provenance;
  nlohmann::json pb = nlohmann::json::parse(t.provenance);
  pb["command_line"] = {"clunk", "sweep", "--shard", "1/2"};
  b.provenance = pb.dump();
  const SweepTable m = merge_tables({a, b}, {"a", "b"});
  nlohmann::json want = nlohmann::json::parse(t.provenance);
  want.erase("command_line");
  CHECK(nlohmann::json::parse(m.provenance) == want);
  pb["scene_sha256"] = "11ee";  // another scene
  b.provenance = pb.dump();
  CHECK_THROWS_WITH_AS(merge_tables({a, b}, {"a", "b"}), doctest::Contains("b: provenance: differs from that of a"), InputError);
}

namespace {

// The short scene's text with `from` replaced by `to` (once), parsed again.
Scene edited_scene(const std::string& from, const std::string& to) {
  std::string text = scene_to_toml(short_scene());
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return parse_scene(text, "edited.toml");
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("sha256: fed a piece at a time it is the hash of the whole") {
  std::string text;
  for (int i = 0; i < 300; ++i) text += static_cast<char>('a' + i % 26);
  for (std::size_t cut : {0, 1, 55, 63, 64, 65, 128, 299, 300}) {
    Sha256 h;
    h.update(std::string_view(text).substr(0, cut));
    h.update(std::string_view(text).substr(cut));
    CHECK(h.hex() == sha256_hex(text));
  }
}

TEST_CASE("sweep: the journal's fingerprint covers the whole scene, not only its numbers") {
  const Scene sc = short_scene();
  const Design d = clearance_design();
  const std::string fp = sweep_fingerprint(sc, d, {});
  // Each edit changes no parameter value, only a name, a switch or a connection: rows computed on the
  // edited scene are another study, so its journal must not be resumed with the original's.
  const std::vector<Scene> edited{edited_scene("[metrics]\n", "[metrics]\nbody = \"J2\"\n"),
                                  edited_scene("damper_in_gap = true", "damper_in_gap = false"),
                                  edited_scene("inertia = \"J1\"", "inertia = \"J2\"")};
  std::set<std::string> seen{fp};
  for (const Scene& e : edited) {
    for (const std::string& p : parameter_paths(sc)) CHECK(get_parameter(e, p) == get_parameter(sc, p));
    CHECK(seen.insert(sweep_fingerprint(e, d, {})).second);
  }
  CHECK(seen.insert(sweep_fingerprint(sc, d, {0, 2})).second);  // another shard
  Design other = d;
  other.cases[4][0] = 0.0011;  // another design
  CHECK(seen.insert(sweep_fingerprint(sc, other, {})).second);
  CHECK(sweep_fingerprint(short_scene(), clearance_design(), {}) == fp);  // the same sweep: the same fingerprint
}

TEST_CASE("sweep: a journal of another sweep, an edited line, a foreign line or a case twice is refused") {
  const Scene sc = short_scene();
  Design d = clearance_design();
  d.cases.resize(3);
  const std::string fp = sweep_fingerprint(sc, d, {});
  std::string journal = journal_header(fp);
  SweepOptions o;
  o.max_new_cases = 2;
  o.on_row = [&](std::size_t i, const Row& r) { journal += journal_line(fp, i, r); };
  const SweepTable part = run_sweep(sc, d, o);
  const auto cols = sweep_columns(d);
  REQUIRE(parse_journal(journal, cols, fp, "j").size() == 2);
  const std::string other_fp = sweep_fingerprint(edited_scene("[metrics]\n", "[metrics]\nbody = \"J2\"\n"), d, {});
  CHECK_THROWS_WITH_AS(parse_journal(journal, cols, other_fp, "j"), doctest::Contains("j: fingerprint: the journal belongs to another sweep"),
                       InputError);
  // a value edited (still a valid row of valid JSON)
  CHECK_THROWS_WITH_AS(parse_journal(replaced(journal, "[0,0.0004,", "[0,0.0005,"), cols, fp, "j"),
                       doctest::Contains("j: line 2: its checksum does not match"), InputError);
  // a line of another sweep's journal (the same columns, the case this one lacks)
  Row r2 = run_sweep_case(sc, d, 2);
  CHECK_THROWS_WITH_AS(parse_journal(journal + journal_line(other_fp, 2, r2), cols, fp, "j"),
                       doctest::Contains("j: line 4: its checksum does not match"), InputError);
  CHECK(parse_journal(journal + journal_line(fp, 2, r2), cols, fp, "j").size() == 3);
  // a case twice, and a line whose case is not its row's
  const std::string first_row = journal.substr(journal.find('\n') + 1, journal.find('\n', journal.find('\n') + 1) - journal.find('\n'));
  CHECK_THROWS_WITH_AS(parse_journal(journal + first_row, cols, fp, "j"), doctest::Contains("j: line 4: case 0 is in the journal twice"),
                       InputError);
  CHECK_THROWS_WITH_AS(parse_journal(journal + journal_line(fp, 2, part.rows[0]), cols, fp, "j"),
                       doctest::Contains("j: line 4: its case differs from its row's"), InputError);
  // rows of cases outside the shard are refused by the sweep
  SweepOptions bad;
  bad.shard = {1, 2};
  bad.done = {{0, part.rows[0]}};
  CHECK_THROWS_AS(run_sweep(sc, d, bad), InputError);
}

TEST_CASE("sweep merge: every table carries its design's identity, and a foreign, missing or edited shard is refused") {
  const Scene sc = short_scene();
  const Design d = clearance_design();  // 5 cases
  const std::string one = format_table(run_sweep(sc, d, {}), "csv");
  std::vector<SweepTable> shards;
  for (std::size_t s = 0; s < 3; ++s) {
    SweepOptions o;
    o.shard = {s, 3};
    shards.push_back(run_sweep(sc, d, o));
  }
  // written and read back, each in another format: the identity comes back, the merge is the one run's
  std::vector<std::string> formats{"csv", "jsonl", have_hdf5() ? "hdf5" : "csv"};
  std::vector<SweepTable> read;
  for (std::size_t s = 0; s < 3; ++s) read.push_back(parse_table(format_table(shards[s], formats[s]), formats[s], "s" + std::to_string(s)));
  for (std::size_t s = 0; s < 3; ++s) {
    CHECK(read[s].identity.design_sha256 == design_fingerprint(sc, d));
    CHECK(read[s].identity.shard.index == s);
    CHECK(read[s].identity.shard.count == 3);
    CHECK(read[s].identity.design_cases == 5);
  }
  const std::vector<std::string> names{"s0", "s1", "s2"};
  CHECK(format_table(merge_tables(read, names), "csv") == one);
  // CRLF line ends and a byte order mark: the same table
  std::string crlf = "\xEF\xBB\xBF";
  for (const char c : format_table(shards[0], "csv")) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  CHECK(format_table(merge_tables({parse_table(crlf, "csv", "s0"), read[1], read[2]}, names), "csv") == one);
  // a missing last shard (cases 2 and its like are no gap between others)
  CHECK_THROWS_WITH_AS(merge_tables({read[0], read[1]}, {"s0", "s1"}), doctest::Contains("merge: shard 2/3: is missing"), InputError);
  // a shard of another design with the same columns
  Design other = d;
  other.cases[1][0] = 0.0005;
  SweepOptions o1;
  o1.shard = {1, 3};
  CHECK_THROWS_WITH_AS(merge_tables({read[0], run_sweep(sc, other, o1), read[2]}, {"s0", "x1", "s2"}),
                       doctest::Contains("x1: design_sha256: is a shard of another sweep than s0"), InputError);
  // an edited row, in every text format
  for (const char* f : {"csv", "jsonl"}) {
    CAPTURE(f);
    const std::string text = format_table(shards[1], f);
    const std::string edited = replaced(text, std::string(f) == "csv" ? "\n1,6e-04," : "{\"case\":1,\"element.k23.clearance\":0.0006,",
                                        std::string(f) == "csv" ? "\n1,6.1e-04," : "{\"case\":1,\"element.k23.clearance\":0.00061,");
    CHECK_THROWS_WITH_AS(parse_table(edited, f, "s1"), doctest::Contains("s1: rows_sha256: the rows differ"), InputError);
  }
  // a row dropped (its shard's case range incomplete), a table without identity
  SweepTable short_shard = shards[0];
  short_shard.rows.pop_back();
  CHECK_THROWS_WITH_AS(merge_tables({short_shard, shards[1], shards[2]}, names), doctest::Contains("s0: cases: 1 rows for the 2 cases"),
                       InputError);
  SweepTable anonymous = shards[2];
  anonymous.identity = {};
  CHECK_THROWS_WITH_AS(merge_tables({shards[0], shards[1], anonymous}, names), doctest::Contains("s2: sweep: the table records no sweep identity"),
                       InputError);
}

TEST_CASE("sweep: a CSV of cases may have a byte order mark, CRLF and '#' lines, and other invisible bytes are named") {
  const Design d = parse_design_csv("\xEF\xBB\xBF# clearance study\r\nelement.k23.clearance\r\n# a note\r\n1e-3\r\n\r\n2e-3\r\n", "c.csv");
  CHECK(d.paths == std::vector<std::string>{"element.k23.clearance"});
  CHECK(d.cases == std::vector<std::vector<double>>{{1e-3}, {2e-3}});
  CHECK_THROWS_WITH_AS(parse_design_csv("time.t_end,\xEF\xBB\xBFmetrics.tw1\n1,0\n", "c.csv"),
                       doctest::Contains("c.csv: line 1: a header name holds a UTF-8 byte order mark"), InputError);
  CHECK_THROWS_WITH_AS(parse_design_csv("time.t_end\x01\n1\n", "c.csv"), doctest::Contains("the control character 0x01"), InputError);
}

TEST_CASE("sweep: a design larger than kMaxDesignCases is refused before it is built") {
  CHECK_THROWS_WITH_AS(grid_design({parse_grid_axis("time.t_end=1:2:1000", "--grid"), parse_grid_axis("metrics.tw1=0:1:1000", "--grid"),
                                    parse_grid_axis("metrics.tw2=0:1:1000", "--grid")}),
                       doctest::Contains("more than the 1000000 cases"), InputError);
  CHECK_THROWS_WITH_AS(lhs_design({{"metrics.tw1", 0.0, 1.0}}, 1000000000, 1), doctest::Contains("--samples: 1000000000: more than"), InputError);
  CHECK_THROWS_AS(random_design({{"metrics.tw1", 0.0, 1.0}}, kMaxDesignCases + 1, 1), InputError);
  std::string csv = "metrics.tw1\n";
  for (std::size_t i = 0; i <= kMaxDesignCases; ++i) csv += "0\n";
  CHECK_THROWS_WITH_AS(parse_design_csv(csv, "c.csv"), doctest::Contains("c.csv: line 1000002: more than the 1000000 cases"), InputError);
  csv.resize(csv.size() - 2);  // exactly kMaxDesignCases cases
  CHECK(parse_design_csv(csv, "c.csv").size() == kMaxDesignCases);
}

TEST_CASE("sweep: a path with many distinct values is validated at its ends") {
  const Scene sc = short_scene();
  Design d;
  d.paths = {"element.k23.clearance"};
  for (std::size_t i = 0; i < 3 * kValidatedValues; ++i) d.cases.push_back({1e-3 + 1e-7 * static_cast<double>(i)});
  CHECK_NOTHROW(validate_design(sc, d, "c.csv"));
  d.cases[1234][0] = -1e-9;  // the smallest value, refused alone
  CHECK_THROWS_WITH_AS(validate_design(sc, d, "c.csv"), doctest::Contains("c.csv: element.k23.clearance: -1e-09: must be finite and >= 0"),
                       InputError);
}

TEST_CASE("sweep: a table that is not UTF-8 is refused naming its line (not an exception of the JSON writer)") {
  Design d = clearance_design();
  d.cases.resize(1);
  SweepTable t = run_sweep(short_scene(), d, {});
  t.provenance = R"({"clunk_version":"0.1.0","git_commit":"abc"})";
  const std::string csv = format_table(t, "csv");
  CHECK_THROWS_WITH_AS(parse_table(replaced(csv, "abc", "a\xFE" "c"), "csv", "t.csv"), doctest::Contains("t.csv: line 2: is not valid UTF-8"),
                       InputError);
  CHECK_THROWS_WITH_AS(parse_table(replaced(csv, "\n0,", "\n0,\xC0\xAF"), "csv", "t.csv"), doctest::Contains("is not valid UTF-8"), InputError);
  CHECK(invalid_utf8_at("a\xD0\x9B\xE2\x82\xAC\xF0\x9F\x98\x80") == std::string_view::npos);  // 1 to 4 bytes
  CHECK(invalid_utf8_at("ab\xED\xA0\x80") == 2);                                              // a surrogate
  CHECK(invalid_utf8_at("abc\xF4\x90\x80\x80") == 3);                                         // above U+10FFFF
  CHECK(invalid_utf8_at("\xE2\x82") == 0);                                                    // cut short
}

TEST_CASE("sweep: a provenance value that cannot be written back as the same comment line is refused") {
  Design d = clearance_design();
  d.cases.resize(1);
  SweepTable t = run_sweep(short_scene(), d, {});
  t.provenance = R"({"clunk_version":"0.1.0","git_commit":"abc"})";
  const std::string csv = format_table(t, "csv");
  // a value ending in '\r' (CRLF line ends strip one) and a NUL inside a value
  CHECK_THROWS_WITH_AS(parse_table(replaced(csv, "0.1.0\n", "0.1.0\r\r\n"), "csv", "t.csv"),
                       doctest::Contains("t.csv: provenance clunk_version: holds a control character"), InputError);
  CHECK_THROWS_WITH_AS(parse_table(replaced(csv, "abc", std::string("a\0c", 3)), "csv", "t.csv"),
                       doctest::Contains("t.csv: provenance git_commit: holds a control character"), InputError);
  // the same from JSON lines, where a line break in a value would split the CSV's comment line
  const std::string jsonl = format_table(t, "jsonl");
  CHECK_THROWS_WITH_AS(parse_table(replaced(jsonl, "\"abc\"", "\"a\\nc\""), "jsonl", "t.jsonl"),
                       doctest::Contains("t.jsonl: provenance git_commit: holds a control character"), InputError);
  CHECK_THROWS_WITH_AS(parse_table(replaced(jsonl, "\"abc\"", "7"), "jsonl", "t.jsonl"),
                       doctest::Contains("t.jsonl: provenance git_commit: is not a string"), InputError);
  // CRLF line ends and a scene text with tabs still read back whole
  const SweepTable crlf = parse_table(replaced(replaced(csv, "0.1.0\n", "0.1.0\r\n"), "abc\n", "abc\r\n"), "csv", "t.csv");
  CHECK(nlohmann::json::parse(crlf.provenance) == nlohmann::json::parse(t.provenance));
}
