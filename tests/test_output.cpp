// The command line's writers (tools/): the sampled CSV read back with strtod equals, bit for bit, what the
// library computes in-process, in the shortest text that does so; it reaches the disk as it is produced
// (never more than AtomicFile's buffer held back) and leaves nothing on an error; the streamed HDF5 file
// reads back exactly; the streamed JSON object is byte for byte nlohmann's dump(2).
#include <doctest/doctest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/simulation.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/read_file.hpp"
#include "clunk/util/json_text.hpp"
#include "output/map_output.hpp"
#include "output/output.hpp"
#include "io/safe_file.hpp"

using namespace clunk;
using namespace clunk::cli;

namespace {

namespace fs = std::filesystem;

// A fresh empty directory for one test, removed with what is in it.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "clunk-test-output-XXXXXX").string();
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const char* name) const { return (path / name).string(); }
};

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// strtod of the whole field (the C library's reading, independent of the writer's std::to_chars).
double read_double(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  REQUIRE_MESSAGE(end == text.c_str() + text.size(), "not a number: '" << text << "'");
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) out.push_back(f);
  return out;
}

// The header and the rows of a CSV written by write_states_csv (its '#' provenance lines skipped).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  Csv c;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("#")) continue;
    if (c.header.empty()) c.header = split(line);
    else c.rows.push_back(split(line));
  }
  return c;
}

std::size_t column_index(const Csv& c, const std::string& name) {
  for (std::size_t i = 0; i < c.header.size(); ++i)
    if (c.header[i] == name) return i;
  FAIL("no column " << name);
  return 0;
}

Scene short_paper_scene(double t_end) {
  Scene sc = paper_scene();
  sc.t_end_s = t_end;
  return sc;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

std::string temporary_of(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

}  // namespace

TEST_CASE("append_shortest: the shortest text that strtod reads back as the same double") {
  const auto text = [](double v) {
    std::string s = "x";  // appends, keeping what is there
    append_shortest(s, v);
    return s.substr(1);
  };
  CHECK(text(0.1) == "0.1");
  CHECK(text(0.0008) == "8e-04");  // the shorter of 0.0008 and 8e-04
  CHECK(text(0.0012) == "0.0012");
  CHECK(text(1e-9) == "1e-09");
  CHECK(text(123.5) == "123.5");
  CHECK(text(100.0) == "100");
  CHECK(text(1e22) == "1e+22");
  CHECK(text(-0.0) == "-0");
  CHECK(text(0.1 + 0.2) == "0.30000000000000004");
  CHECK(text(std::numeric_limits<double>::denorm_min()) == "5e-324");
  CHECK(text(-std::numeric_limits<double>::min()) == "-2.2250738585072014e-308");
  CHECK(text(std::numeric_limits<double>::max()) == "1.7976931348623157e+308");
  CHECK(text(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(shortest_number_text(2.5e-5) == "2.5e-05");

  // Random bit patterns (every finite double is as likely as any other) and random values of the size of
  // a simulation's: each reads back exactly, in no more characters than 17 significant digits take.
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> uniform(-1e4, 1e4);
  for (int i = 0; i < 200000; ++i) {
    const double v = i % 2 ? std::bit_cast<double>(rng()) : uniform(rng);
    if (!std::isfinite(v)) continue;
    const std::string s = text(v);
    REQUIRE_MESSAGE(same_bits(read_double(s), v), s);
    char g17[40];
    std::snprintf(g17, sizeof g17, "%.17g", v);
    REQUIRE(s.size() <= std::strlen(g17));
  }
}

TEST_CASE("JSON doubles from nlohmann::json read back as the same double") {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const double v = std::bit_cast<double>(rng());
    if (!std::isfinite(v)) continue;
    const std::string s = nlohmann::json(v).dump();
    REQUIRE_MESSAGE(same_bits(nlohmann::json::parse(s).get<double>(), v), s);
    REQUIRE_MESSAGE(same_bits(read_double(s), v), s);
  }
}

TEST_CASE("json_text: nlohmann's layout byte for byte, each real in the shortest text that reads back") {
  using clunk::append_json_number;
  using clunk::json_text;
  // Reals whose shortest digits Grisu2 also finds, in every branch of nlohmann's number format (integral
  // with ".0", a point inside, 0.000ddd, exponent of one, two and three digits, signed zero), with strings
  // that need escaping, non-ASCII text, nesting, empty containers, integers of both signs and non-finite
  // reals (null): the text must be dump()'s at every indentation.
  const nlohmann::json doc = {
      {"reals", {0.025, 80.0, 1e-13, 1.5e-07, -0.0, 0.0, 1e22, 1e15, 1e16, 123456.789, -0.000125, 1e-4, 5e-324, 1.7976931348623157e308,
                 std::nan(""), -std::numeric_limits<double>::infinity()}},
      {"ints", {0, -7, 42, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::uint64_t>::max()}},
      {"text", {"plain", "quote \" and \\ back", "tab\tnew\nline\u0001", "J\u00e4ger \u2013 \u00b5s"}},
      {"nest", {{"a", nlohmann::json::array()}, {"b", nlohmann::json::object()}, {"c", {{"d", {true, false, nullptr}}}}}},
      {"z", "last"}};
  for (int indent : {-1, 0, 1, 2, 4}) CHECK(json_text(doc, indent) == doc.dump(indent));
  // An ordered_json (the sweep tables' JSON lines) keeps its members' insertion order, as its dump() does.
  const nlohmann::ordered_json row = {{"z", 0.1}, {"a", {1, 2.5, "x"}}, {"m", nullptr}};
  for (int indent : {-1, 2}) CHECK(json_text(row, indent) == row.dump(indent));
  // Any real: reads back bit for bit, and is never longer than nlohmann's Grisu2 text.
  std::mt19937_64 rng(11);
  std::size_t shorter = 0;
  for (int i = 0; i < 100000; ++i) {
    const double v = std::bit_cast<double>(rng());
    if (!std::isfinite(v)) continue;
    std::string s;
    append_json_number(s, v);
    const std::string g = nlohmann::json(v).dump();
    REQUIRE_MESSAGE(same_bits(nlohmann::json::parse(s).get<double>(), v), s);
    REQUIRE_MESSAGE(same_bits(read_double(s), v), s);
    REQUIRE_MESSAGE(s.size() <= g.size(), s << " vs " << g);
    shorter += s.size() < g.size();
  }
  MESSAGE(shorter << " of 100000 random doubles one digit shorter than Grisu2's");
  // Invalid UTF-8 is refused as nlohmann refuses it.
  CHECK_THROWS_AS(json_text(nlohmann::json("bad \xff byte")), nlohmann::json::type_error);
}

TEST_CASE("simulate CSV: every value read back with strtod is bit for bit the library's, in its shortest text") {
  TempDir dir;
  const std::string path = dir.file("s.csv");
  const double t_end = 0.2504, rate = 3000.0;  // 1/rate is not a binary fraction, and the grid misses t_end
  const Solution sol = simulate(short_paper_scene(t_end));
  REQUIRE(sol.events().size() > 5);  // impacts inside the span: the accelerations jump
  write_solution_csv(path, false, sol, rate, "# a comment line\n");
  const Csv csv = read_csv(path);

  const Model& m = sol.model();
  REQUIRE(csv.header.size() == 1 + 4 * static_cast<std::size_t>(m.n_inertias()) + 2 * static_cast<std::size_t>(m.n_elements()));
  REQUIRE(csv.rows.size() == 753);  // t = k/3000 for k = 0 ... 751, then t_end itself
  std::size_t compared = 0, nonzero_alpha = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::vector<std::string>& row = csv.rows[r];
    REQUIRE(row.size() == csv.header.size());
    const double t = read_double(row[column_index(csv, "t_s")]);
    const double t_want = r + 1 < csv.rows.size() ? 0.0 + static_cast<double>(r) / rate : t_end;
    REQUIRE(same_bits(t, t_want));
    const State s = sol.state(t);
    const Eigen::VectorXd Te = sol.torque(t);
    std::vector<std::pair<std::string, double>> want;
    for (int i = 0; i < m.n_inertias(); ++i) {
      const std::string& n = m.inertias()[static_cast<std::size_t>(i)].name;
      want.push_back({"theta_" + n + "_rad", s.theta_rad(i)});
      want.push_back({"omega_" + n + "_rad_s", s.omega_rad_s(i)});
      want.push_back({"alpha_" + n + "_rad_s2", s.alpha_rad_s2(i)});
      want.push_back({"Te_" + n + "_N_m", Te(i)});
      nonzero_alpha += s.alpha_rad_s2(i) != 0.0 ? 1 : 0;
    }
    for (int e = 0; e < m.n_elements(); ++e) {
      const std::string& n = m.element(e).name;
      want.push_back({"psi_" + n + "_rad", sol.twist(e, t)});
      want.push_back({"torque_" + n + "_N_m", sol.element_torque(e, t)});
    }
    for (const auto& w : want) {  // no structured binding: INFO captures it, which clang 14 refuses
      const std::string& name = w.first;
      const double value = w.second;
      const std::string& field = row[column_index(csv, name)];
      INFO(name << " at t = " << field);
      REQUIRE(same_bits(read_double(field), value));
      CHECK(field == shortest_number_text(value));  // the shortest such text, not merely one that reads back
      ++compared;
    }
  }
  CHECK(compared == csv.rows.size() * (csv.header.size() - 1));
  CHECK(nonzero_alpha > csv.rows.size());  // real data, not zeros
}

TEST_CASE("simulate CSV: the rows reach the disk as they are produced, no more than the buffer held back") {
  TempDir dir;
  const std::string path = dir.file("long.csv");
  const Solution sol = simulate(short_paper_scene(0.2));
  const Model& m = sol.model();
  constexpr std::size_t kProbe = 15000;  // the row at which the temporary is measured
  std::size_t calls = 0;
  off_t on_disk = -1;
  const auto state = [&](double t) {
    if (calls++ == kProbe) {
      struct stat st {};
      REQUIRE(::stat(temporary_of(path).c_str(), &st) == 0);
      on_disk = st.st_size;
    }
    return sol.state(t);
  };
  write_states_csv(path, false, m, sol.t_begin(), sol.t_end(), 100000.0, state,
                   [&](double t, const State&) { return sol.configuration(t); }, [&](double t) { return sol.torque(t); });
  REQUIRE(calls == 20001);
  CHECK(!exists(temporary_of(path)));
  // The bytes before row kProbe (the header line and kProbe rows): all but at most a buffer of them are in
  // the file by the time row kProbe is computed.
  const std::string text = *read_whole_file(path);
  std::size_t before = 0;
  for (std::size_t lines = 0; lines < kProbe + 1; ++lines) before = text.find('\n', before) + 1;
  REQUIRE(before > 40 * AtomicFile::kBufferBytes);  // a file of many buffers, so the bound means something
  CHECK(static_cast<std::size_t>(on_disk) <= before);
  CHECK(static_cast<std::size_t>(on_disk) + AtomicFile::kBufferBytes >= before);
}

TEST_CASE("simulate CSV: an error while writing leaves neither the file nor a temporary") {
  TempDir dir;
  const std::string path = dir.file("s.csv");
  const Solution sol = simulate(short_paper_scene(0.2));
  std::size_t calls = 0;
  const auto failing = [&](double t) {
    if (++calls == 15000) throw NumericalError("a numerical failure at row 15000");
    return sol.state(t);
  };
  const auto config = [&](double t, const State&) { return sol.configuration(t); };
  const auto torque = [&](double t) { return sol.torque(t); };
  CHECK_THROWS_AS(write_states_csv(path, false, sol.model(), 0.0, 0.2, 100000.0, failing, config, torque), NumericalError);
  CHECK(calls == 15000);  // it failed after megabytes had been written
  CHECK(!exists(path));
  CHECK(!exists(temporary_of(path)));
  CHECK(fs::is_empty(dir.path));

  // An existing file is kept without --force, and replaced whole with it.
  write_states_csv(path, false, sol.model(), 0.0, 0.2, 1000.0, [&](double t) { return sol.state(t); }, config, torque);
  const std::string first = *read_whole_file(path);
  CHECK_THROWS_AS(write_states_csv(path, false, sol.model(), 0.0, 0.1, 1000.0, [&](double t) { return sol.state(t); }, config, torque),
                  InputError);
  CHECK(*read_whole_file(path) == first);
  calls = 0;
  CHECK_THROWS_AS(write_states_csv(path, true, sol.model(), 0.0, 0.2, 100000.0, failing, config, torque), NumericalError);
  CHECK(*read_whole_file(path) == first);  // the failed replacement left the old file as it was
  write_states_csv(path, true, sol.model(), 0.0, 0.1, 1000.0, [&](double t) { return sol.state(t); }, config, torque);
  CHECK(read_csv(path).rows.size() == 101);
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);
}

TEST_CASE("SampleTimes: the grid one time at a time, checked before the first") {
  SampleTimes a(0.0, 1.0, 4.0);
  CHECK(a.size() == 5);
  std::vector<double> got;
  for (double t; a.next(&t);) got.push_back(t);
  CHECK(got == std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0});
  double t = -1.0;
  CHECK(!a.next(&t));
  CHECK(t == -1.0);
  SampleTimes b(0.0, 1.0, 3.0);  // the grid misses t_end: it is added
  got.clear();
  for (double x; b.next(&x);) got.push_back(x);
  CHECK(got == std::vector<double>{0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0});
  CHECK(b.size() == 4);
  SampleTimes c(2.0, 2.0, 10.0);
  CHECK(c.size() == 1);
  CHECK_THROWS_AS(SampleTimes(1e6, 1e6 + 1e-6, 1e13), InputError);  // 1/rate below the resolution of time there
  CHECK_THROWS_AS(SampleTimes(0.0, 1e4, 1e4), InputError);             // more than kMaxSamples
  CHECK_THROWS_AS(SampleTimes(1.0, 0.0, 10.0), InputError);
}

TEST_CASE("JsonObjectStream: byte for byte nlohmann::json's dump(2)") {
  nlohmann::json events = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) events.push_back({{"t_s", 0.1 * i + 1e-9}, {"element", "k23"}, {"from", i - 1}, {"to", 1 - i}});
  events.back()["friction"] = true;
  const nlohmann::json nested{{"a", {1, 2, {{"x", nlohmann::json::array()}}}}, {"b", nlohmann::json::object()},
                              {"text", "two\nlines, a \"quote\" and \xc3\xa9"}};
  nlohmann::json doc;
  doc["events"] = events;
  doc["empty"] = nlohmann::json::array();
  doc["nested"] = nested;
  doc["scene"] = "paper";
  doc["t_end_s"] = 0.15;

  std::ostringstream out;
  JsonObjectStream j(out);
  j.member("empty", nlohmann::json::array());
  j.array_member("events", events.size(), [&](std::size_t i) { return events[i]; });
  j.member("nested", nested);
  j.member("scene", "paper");
  j.member("t_end_s", 0.15);
  j.end();
  CHECK(out.str() == doc.dump(2) + "\n");

  std::ostringstream none;
  JsonObjectStream e(none);
  e.array_member("events", 0, [](std::size_t) { return nlohmann::json(); });
  e.end();
  CHECK(none.str() == nlohmann::json{{"events", nlohmann::json::array()}}.dump(2) + "\n");

  std::ostringstream bad;
  JsonObjectStream b(bad);
  b.member("scene", "x");
  CHECK_THROWS_AS(b.member("events", 1), std::logic_error);  // out of nlohmann's (sorted) order
}

TEST_CASE("clunk map --json, written case by case, is the whole tree's text byte for byte") {
  MapOptions o;
  o.simulation.t_end_s = 0.3;
  o.threads = 1;
  const Scene sc = paper_scene();
  // Tm = 40 N m, r = 0.05 never crosses the gap: a case with no impacts (an empty array, no t_c_s).
  const MapResult r = run_map(sc, MapGrid{{40.0, 110.0}, {0.05, 1.35}}, o);
  const nlohmann::json tree = map_json(sc, r, o);
  REQUIRE(tree["cases"].size() == 4);
  REQUIRE(tree["cases"][0]["impacts"].empty());
  REQUIRE(!tree["cases"][0].contains("t_c_s"));
  REQUIRE(!tree["cases"][1]["impacts"].empty());  // the others carry impacts and their metrics
  REQUIRE(tree["cases"][1]["impacts"][0].contains("label"));
  REQUIRE(tree["cases"][1]["impacts"][0].contains("Q7star_rad_s2"));
  std::ostringstream out;
  write_map_json(out, sc, r, o);
  CHECK(out.str() == json_text(tree, 2) + "\n");
  CHECK(nlohmann::json::parse(out.str()) == tree);  // read back by nlohmann's parser: the same values
}

TEST_CASE("Hdf5Writer: a table of many blocks reads back cell for cell, and the same table gives the same bytes" *
          doctest::skip(!hdf5_available())) {
  TempDir dir;
  SweepTable t;
  t.columns = {{"case", ColumnType::integer}, {"x", ColumnType::real}, {"error", ColumnType::text}};
  const std::size_t n = 2 * Hdf5Writer::kBlockRows + 123;  // two full blocks and a part
  for (std::size_t i = 0; i < n; ++i) {
    Row r{static_cast<std::int64_t>(i), std::sin(0.001 * static_cast<double>(i)) * 1e-3, "row " + std::to_string(i)};
    if (i % 1000 == 7) r[1] = std::monostate{};  // missing cells: NaN, and "" for text
    if (i % 1000 == 8) r[2] = std::monostate{};
    t.rows.push_back(r);
  }
  const auto write = [&](const std::string& path) {
    Hdf5Writer w(path, path);
    w.begin_table("", t.columns, t.rows.size());
    for (const Row& r : t.rows) w.add_row(r);
    w.add_attributes({{"note", "streamed"}});
    w.close();
  };
  write(dir.file("a.h5"));
  write(dir.file("b.h5"));
  const std::string bytes = *read_whole_file(dir.file("a.h5"));
  CHECK(bytes == *read_whole_file(dir.file("b.h5")));
  const SweepTable back = hdf5_table_read(bytes, "a.h5");
  REQUIRE(back.columns.size() == 3);
  REQUIRE(back.rows.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(std::get<std::int64_t>(back.rows[i][0]) == static_cast<std::int64_t>(i));
    if (i % 1000 == 7) CHECK(std::holds_alternative<std::monostate>(back.rows[i][1]));
    else REQUIRE(same_bits(std::get<double>(back.rows[i][1]), std::get<double>(t.rows[i][1])));
    if (i % 1000 == 8) CHECK(std::holds_alternative<std::monostate>(back.rows[i][2]));
    else REQUIRE(std::get<std::string>(back.rows[i][2]) == "row " + std::to_string(i));
  }

  // Never over an existing file (nor through a link): InputError, and the file is untouched.
  CHECK_THROWS_AS(Hdf5Writer(dir.file("a.h5"), "a.h5"), InputError);
  CHECK(*read_whole_file(dir.file("a.h5")) == bytes);
  // A table that gets fewer rows than it declared is an error, not a file with zeros in it.
  Hdf5Writer w(dir.file("c.h5"), "c.h5");
  w.begin_table("", t.columns, 10);
  w.add_row(t.rows[0]);
  CHECK_THROWS_AS(w.close(), NumericalError);
}
