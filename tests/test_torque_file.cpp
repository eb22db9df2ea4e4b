// Excitation type "file": a measured torque trace read from CSV. Against the same torques written as inline
// tables (the excitation the trace must become), a hand-built step table for "previous", the unmerged rows
// for the collinear merge, every error a trace can have, and the scene's TOML round trip with the file's hash.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/scene/torque_file.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/sha256.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {

namespace fs = std::filesystem;

// A directory of its own for this process's trace files.
fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() / (std::string("clunk_torque_file_") + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Removes the directory when the test program ends.
struct RemoveWorkDir {
  ~RemoveWorkDir() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path(ec) / (std::string("clunk_torque_file_") + std::to_string(::getpid())), ec);
  }
} const remove_work_dir;

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = work_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// The paper's model and initial rule under `excitation` (a TOML [excitation] table), t in [0, t_end].
std::string scene_text(const std::string& excitation, double t_end = 0.2) {
  const std::string paper(paper_scene_text());
  return paper.substr(0, paper.find("[excitation]")) + excitation + "\n[time]\nt_end = " + shortest_number_text(t_end) + "\n";
}

std::string file_excitation(const std::string& file, const std::string& more = "") {
  return "[excitation]\ntype = \"file\"\ninertia = \"J1\"\nfile = \"" + file + "\"\ntime = \"t_s\"\ncolumn = \"T_N_m\"\n" + more;
}

std::string table_excitation(const std::vector<double>& t, const std::vector<double>& q) {
  std::string ts, qs;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k) ts += ", ", qs += ", ";
    ts += shortest_number_text(t[k]);
    qs += shortest_number_text(q[k]);
  }
  return "[excitation]\ntype = \"table\"\ninertia = \"J1\"\nt = [" + ts + "]\ntorque = [" + qs + "]\n";
}

std::string csv(const std::vector<double>& t, const std::vector<double>& q) {
  std::string s = "# a measured-like trace\nt_s,speed_rpm,T_N_m\n";
  for (std::size_t k = 0; k < t.size(); ++k) s += shortest_number_text(t[k]) + ",1500," + shortest_number_text(q[k]) + "\n";
  return s;
}

// A tip-out with a wiggle: no three rows on one line, so nothing merges.
void tip_out(std::vector<double>& t, std::vector<double>& q) {
  for (int k = 0; k <= 40; ++k) {
    t.push_back(0.005 * k);
    q.push_back(k < 5 ? 80.0 + 0.3 * k * k : k < 15 ? 80.0 - 8.0 * (k - 5) + 1.5 * std::sin(k) : 2.0 * std::cos(0.7 * k));
  }
}

void same_events(const Solution& a, const Solution& b) {
  REQUIRE(a.events().size() == b.events().size());
  for (std::size_t i = 0; i < a.events().size(); ++i) {
    CHECK(a.events()[i].t_s == b.events()[i].t_s);
    CHECK(a.events()[i].element == b.events()[i].element);
    CHECK(a.events()[i].to == b.events()[i].to);
  }
}

std::string error_of(const std::string& text, const std::string& source) {
  try {
    (void)parse_scene(text, source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("torque file: a trace equal to an inline table is the same excitation and gives the same events, exactly") {
  std::vector<double> t, q;
  tip_out(t, q);
  const std::string path = write("tip_out.csv", csv(t, q));
  const Scene file = parse_scene(scene_text(file_excitation(path)), "f.toml");
  const Scene table = parse_scene(scene_text(table_excitation(t, q)), "f.toml");
  REQUIRE(file.excitation.channels().size() == 1);
  const auto& p = file.excitation.channels()[0].points;
  REQUIRE(p.size() == t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    CHECK(p[k].t_s == t[k]);
    CHECK(p[k].torque_N_m == q[k]);
  }
  const Solution a = test::run_scene(file), b = test::run_scene(table);
  CHECK(a.events().size() >= 2);  // the tip-out crosses the backlash
  same_events(a, b);
}

TEST_CASE("torque file: interpolation = \"previous\" is the hand-built step table") {
  const std::vector<double> t{0.0, 0.02, 0.05, 0.06, 0.09, 0.15, 0.2}, q{80.0, 60.0, 60.0, 10.0, -20.0, -5.0, 0.0};
  const std::string path = write("steps.csv", csv(t, q));
  const Scene file = parse_scene(scene_text(file_excitation(path, "interpolation = \"previous\"\n")), "f.toml");
  // Each row's value until the next row's time; the repeated 60 adds no step.
  const std::vector<double> st{0.0, 0.02, 0.02, 0.06, 0.06, 0.09, 0.09, 0.15, 0.15, 0.2, 0.2},
      sq{80.0, 80.0, 60.0, 60.0, 10.0, 10.0, -20.0, -20.0, -5.0, -5.0, 0.0};
  const Scene table = parse_scene(scene_text(table_excitation(st, sq)), "f.toml");
  const auto& p = file.excitation.channels()[0].points;
  REQUIRE(p.size() == st.size());
  for (std::size_t k = 0; k < st.size(); ++k) {
    CHECK(p[k].t_s == st[k]);
    CHECK(p[k].torque_N_m == sq[k]);
  }
  CHECK(file.excitation.torque(0.055)(0) == 60.0);
  CHECK(file.excitation.torque(0.06)(0) == 10.0);  // the row's own value at its time
  same_events(test::run_scene(file), test::run_scene(table));
}

TEST_CASE("torque file: collinear rows merge to the corners and give the unmerged trace's events to 1e-12 s") {
  // A ramp 80 -> 0 N m over [0.03, 0.07] s sampled every 0.1 ms, flat before and after: 2001 rows, 4 corners.
  std::vector<double> t, q;
  for (int k = 0; k <= 2000; ++k) {
    t.push_back(1e-4 * k);
    q.push_back(t.back() <= 0.03 ? 80.0 : t.back() >= 0.07 ? 0.0 : 80.0 - 2000.0 * (t.back() - 0.03));
  }
  const std::string path = write("ramp.csv", csv(t, q));
  const Scene merged = parse_scene(scene_text(file_excitation(path)), "f.toml");
  const Scene unmerged = parse_scene(scene_text(table_excitation(t, q)), "f.toml");
  const auto& p = merged.excitation.channels()[0].points;
  REQUIRE(p.size() == 4);
  CHECK(p[0].t_s == 0.0);
  CHECK(p[1].t_s == t[300]);
  CHECK(p[2].t_s == t[700]);
  CHECK(p[3].t_s == t[2000]);
  const Solution a = test::run_scene(merged), b = test::run_scene(unmerged);
  REQUIRE(a.events().size() == b.events().size());
  CHECK(a.events().size() >= 2);
  for (std::size_t i = 0; i < a.events().size(); ++i) {
    CHECK(std::abs(a.events()[i].t_s - b.events()[i].t_s) <= 1e-12);
    CHECK(a.events()[i].to == b.events()[i].to);
  }
}

TEST_CASE("merge_collinear: exactly collinear rows go, corners stay, every dropped row lies on its piece") {
  const std::vector<Breakpoint> line{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 0}, {5, -3}, {6, -3}};
  const std::vector<Breakpoint> m = merge_collinear(line);
  REQUIRE(m.size() == 4);
  CHECK(m[1].t_s == 3.0);
  CHECK(m[2].t_s == 5.0);
  // A corner of one part in 1e9 is no rounding: it stays.
  CHECK(merge_collinear({{0, 0}, {1, 1 + 1e-9}, {2, 2}}).size() == 3);
  // Near-collinear rows (a line through rounded decimal samples) merge, and each dropped row is within its
  // rounding bound of the merged pieces.
  std::vector<Breakpoint> rows;
  for (int k = 0; k <= 1000; ++k) {
    double v = 0.0;
    std::string why;
    const std::string text = shortest_number_text(3.7 - 1.3e3 * (1e-5 * k));
    REQUIRE(parse_number_text(text, v, why));
    rows.push_back({1e-5 * k, v});
  }
  const std::vector<Breakpoint> r = merge_collinear(rows);
  CHECK(r.size() < 10);
  std::size_t j = 0;
  for (const Breakpoint& b : rows) {
    while (r[j + 1].t_s < b.t_s) ++j;
    const double s = (r[j + 1].torque_N_m - r[j].torque_N_m) / (r[j + 1].t_s - r[j].t_s);
    CHECK(std::abs(r[j].torque_N_m + s * (b.t_s - r[j].t_s) - b.torque_N_m) <= 1e-12);
  }
}

TEST_CASE("torque file: scale and offset") {
  std::vector<double> t, q;
  tip_out(t, q);
  const std::string path = write("scaled.csv", csv(t, q));
  const Scene file = parse_scene(scene_text(file_excitation(path, "scale = 0.5\noffset = -12.0\n")), "f.toml");
  std::vector<double> sq;
  for (double v : q) sq.push_back(0.5 * v - 12.0);
  const Scene table = parse_scene(scene_text(table_excitation(t, sq)), "f.toml");
  const auto& p = file.excitation.channels()[0].points;
  REQUIRE(p.size() == sq.size());
  for (std::size_t k = 0; k < sq.size(); ++k) CHECK(p[k].torque_N_m == sq[k]);
  same_events(test::run_scene(file), test::run_scene(table));
  // Parameter paths reach them and re-read the trace.
  const std::vector<std::string> paths = parameter_paths(file);
  CHECK(std::find(paths.begin(), paths.end(), "excitation.0.scale") != paths.end());
  CHECK(get_parameter(file, "excitation.0.offset") == -12.0);
  const Scene doubled = with_parameters(file, {{"excitation.0.scale", 1.0}, {"excitation.0.offset", 0.0}});
  for (std::size_t k = 0; k < q.size(); ++k) CHECK(doubled.excitation.channels()[0].points[k].torque_N_m == q[k]);
}

TEST_CASE("torque file: the scene's TOML names the file and its SHA-256; a changed trace is another scene") {
  std::vector<double> t, q;
  tip_out(t, q);
  const std::string bytes = csv(t, q);
  const std::string path = write("round.csv", bytes);
  const Scene sc = parse_scene(scene_text(file_excitation(path, "interpolation = \"previous\"\n")), "f.toml");
  const std::string text = scene_to_toml(sc);
  CHECK(text.find("type = \"file\"\ninertia = \"J1\"\nfile = \"" + path + "\"\ntime = \"t_s\"\ncolumn = \"T_N_m\"\nscale = 1.0\n"
                  "offset = 0.0\ninterpolation = \"previous\"\nsha256 = \"" + sha256_hex(bytes) + "\"\n") != std::string::npos);
  const Scene back = parse_scene(text, "f.toml");
  CHECK(scene_to_toml(back) == text);
  CHECK(back.excitation.channels()[0].points.size() == sc.excitation.channels()[0].points.size());
  // One value changed in the file: the written scene refuses it, and the scene read afresh hashes otherwise.
  write("round.csv", bytes + "0.205,1500,0.5\n");
  CHECK(error_of(text, "f.toml").find("f.toml: excitation[1].sha256: is " + sha256_hex(bytes) + ", but '" + path + "' has SHA-256 ") == 0);
  CHECK(scene_to_toml(parse_scene(scene_text(file_excitation(path, "interpolation = \"previous\"\n")), "f.toml")) != text);
}

TEST_CASE("torque file: a relative path is taken from the scene file's directory") {
  const fs::path dir = work_dir() / "scenes";
  fs::create_directories(dir);
  std::vector<double> t, q;
  tip_out(t, q);
  std::ofstream(dir / "trace.csv", std::ios::binary) << csv(t, q);
  std::ofstream(dir / "s.toml", std::ios::binary) << scene_text(file_excitation("trace.csv"));
  const Scene sc = load_scene((dir / "s.toml").string());
  CHECK(sc.excitation.channels()[0].points.size() == t.size());
  CHECK(trace_path("trace.csv", "a/b/s.toml") == fs::path("a/b/trace.csv"));
  CHECK(trace_path("trace.csv", "<paper scene>") == fs::path("trace.csv"));  // no directory: the working one
  CHECK(trace_path("/x/trace.csv", "a/s.toml") == fs::path("/x/trace.csv"));
}

TEST_CASE("torque file: errors name the scene, the field, the trace file, its line and column") {
  const auto err = [](const std::string& name, const std::string& body, const std::string& more = "") {
    const std::string path = write(name, body);
    return std::pair{path, error_of(scene_text(file_excitation(path, more)), "s.toml")};
  };
  const std::string head = "t_s,T_N_m\n";
  {
    const auto [p, e] = err("down.csv", head + "0,1\n0.1,2\n0.1,3\n0.3,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p + "' line 4, column 1: time must increase (0.1 after 0.1)");
  }
  {
    const auto [p, e] = err("nan.csv", head + "0,1\n0.1,nan\n0.3,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p + "' line 3, column 2: 'T_N_m' value 'nan' must be finite");
  }
  {
    const auto [p, e] = err("inf.csv", head + "0,1\ninf,2\n0.3,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p + "' line 3, column 1: 't_s' value 'inf' must be finite");
  }
  {
    const auto [p, e] = err("column.csv", "t_s,T_Nm\n0,1\n0.3,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p + "' header: no column 'T_N_m'");
  }
  {
    const auto [p, e] = err("empty.csv", "");
    CHECK(e == "s.toml: excitation.file: '" + p + "' header: no header line (the file is empty or holds only comments)");
  }
  {
    const auto [p, e] = err("late.csv", head + "0.01,1\n0.3,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p +
                   "' line 2: 't_s' starts at 0.01 s, after the run's start t_begin = 0 s (the trace must cover the run)");
  }
  {
    const auto [p, e] = err("short.csv", "# measured\n" + head + "0,1\n0.1,4\n0.15,4\n");
    CHECK(e == "s.toml: excitation.file: '" + p +
                   "' line 5: 't_s' ends at 0.15 s, before the run's end t_end = 0.2 s (the trace must cover the run)");
  }
  {
    const auto [p, e] = err("huge.csv", head + "0,1e300\n0.3,4\n", "scale = 1e10\n");
    CHECK(e == "s.toml: excitation.file: '" + p + "' line 2: 'T_N_m' value 1e+300 times scale plus offset is beyond the range of a double");
  }
  {
    const auto [p, e] = err("interp.csv", head + "0,1\n0.3,4\n", "interpolation = \"cubic\"\n");
    CHECK(e == "s.toml: excitation.interpolation: must be \"linear\" or \"previous\", got \"cubic\"");
  }
  const std::string none = (work_dir() / "none.csv").string();
  CHECK(error_of(scene_text(file_excitation(none)), "s.toml") == "s.toml: excitation.file: '" + none + "' cannot be opened (no such file)");
  const std::string dir = work_dir().string();
  CHECK(error_of(scene_text(file_excitation(dir)), "s.toml") == "s.toml: excitation.file: '" + dir + "' is not a regular file");
  CHECK(error_of(scene_text(file_excitation("/dev/zero")), "s.toml") == "s.toml: excitation.file: '/dev/zero' is not a regular file");
  CHECK(error_of(scene_text(file_excitation("")), "s.toml") == "s.toml: excitation.file: must not be empty");
  CHECK(error_of(scene_text("[excitation]\ntype = \"file\"\ninertia = \"J1\"\nfile = \"x.csv\"\ntime = \"t_s\"\n"), "s.toml") ==
        "s.toml: excitation.column: is required");
}

TEST_CASE("torque file: the worked example doc/scenes/tip-in-trace.toml reads its committed trace and round-trips") {
  const std::string source = std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/tip-in-trace.toml";
  const Scene sc = load_scene(source);
  REQUIRE(sc.excitation_files.size() == 1);
  std::ifstream in(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/tip-in-trace.csv", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(sc.excitation_files[0]->sha256 == sha256_hex(bytes));
  const auto& p = sc.excitation.channels()[0].points;
  CHECK(p.size() <= 501);
  CHECK(p.size() > 400);
  CHECK(p.front().torque_N_m == -9.59);  // the first row, as the file holds it
  const std::string text = scene_to_toml(sc);
  const Scene back = parse_scene(text, source);
  CHECK(scene_to_toml(back) == text);
  REQUIRE(back.excitation.channels()[0].points.size() == p.size());
  for (std::size_t k = 0; k < p.size(); ++k) CHECK(back.excitation.channels()[0].points[k].torque_N_m == p[k].torque_N_m);
  CHECK(test::run_scene(sc).events().size() >= 2);  // the tip-in closes the backlash
}
