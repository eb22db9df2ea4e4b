// clunk sweep: a design of cases over scene parameters -> one tidy table (CSV, JSON lines, HDF5), with
// threads, a progress bar, resume, shards and `clunk sweep merge`. The logic is in lib/clunk/sweeps; this
// file is the command line (doc/sweeps.md).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

#include "io/progress.hpp"
#include "clunk/errors.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/simulation.hpp"
#include "clunk/util/read_file.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/provenance.hpp"
#include "io/safe_file.hpp"

namespace clunk::cli {
namespace {

struct SweepArgs {
  SceneArgs scene;  // --scene, --set: the scene before the design
  std::string out, format, cases, shard;
  std::vector<std::string> grid, lhs, random;
  std::size_t samples = 0, limit = 0;
  std::uint64_t seed = 1;
  int threads = 1;
  bool force = false, quiet = false;
  std::vector<std::string> inputs;  // merge
  CLI::App* app = nullptr;
  CLI::App* merge = nullptr;
};

std::string output_format(const std::string& flag_value, const std::string& out) {
  if (!flag_value.empty()) return flag_value;
  const std::string f = format_from_extension(out);
  if (f.empty()) throw InputError("--out", out, "cannot tell the format from the extension (.csv, .jsonl, .h5), use --format");
  return f;
}

void check_format(const std::string& format) {
  if (format == "hdf5" && !have_hdf5())
    throw InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
}

std::string read_file(const std::string& path, const std::string& flag) {
  auto text = read_whole_file(path);
  if (!text) throw InputError(flag, path, "cannot be read");
  return std::move(*text);
}

void write_all(int fd, std::string_view data, const std::string& shown) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OutputError(shown, std::string("write failed: ") + (n < 0 ? std::strerror(errno) : "no progress"));
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

void write_table(const SweepTable& t, const std::string& out, const std::string& format, bool force) {
  AtomicFile f(out, force);
  stream_table(t, format, [&](std::string_view piece) { f.write(piece); });
  f.commit();
}

Design design_of(const SweepArgs& a, std::string* source) {
  const int kinds = (a.grid.empty() ? 0 : 1) + (a.lhs.empty() ? 0 : 1) + (a.random.empty() ? 0 : 1) + (a.cases.empty() ? 0 : 1);
  if (kinds != 1) throw InputError("--grid/--lhs/--random/--cases", "design", "give exactly one kind of design");
  const bool sampled = !a.lhs.empty() || !a.random.empty();
  needs_flag(*a.app, "--samples", sampled, "--lhs/--random", "applies only to a sampled design");
  needs_flag(*a.app, "--seed", sampled, "--lhs/--random", "applies only to a sampled design");
  if (!a.grid.empty()) {
    std::vector<GridAxis> axes;
    for (const std::string& g : a.grid) axes.push_back(parse_grid_axis(g, "--grid"));
    *source = "--grid";
    return grid_design(axes);
  }
  if (!a.cases.empty()) {
    *source = a.cases;
    return load_design_csv(a.cases);
  }
  if (a.app->count("--samples") == 0) throw InputError("--samples", "samples", "is required with --lhs or --random");
  std::vector<SampleRange> ranges;
  const std::string flag = a.lhs.empty() ? "--random" : "--lhs";
  for (const std::string& r : a.lhs.empty() ? a.random : a.lhs) ranges.push_back(parse_sample_range(r, flag));
  *source = flag;
  return a.lhs.empty() ? random_design(ranges, a.samples, a.seed) : lhs_design(ranges, a.samples, a.seed);
}

int run_sweep_command(const SweepArgs& a) {
  if (a.out.empty()) throw InputError("--out", "out", "is required (the table to write: .csv, .jsonl or .h5)");
  const std::string format = output_format(a.format, a.out);
  check_format(format);
  const Scene sc = open_scene(a.scene);
  std::string source;
  const Design design = design_of(a, &source);
  const Shard shard = a.shard.empty() ? Shard{} : parse_shard(a.shard, "--shard");
  validate_design(sc, design, source);
  if (sc.model->clearance_elements().empty()) throw InputError(sc.source, "element", "the scene has no clearance element");
  const std::vector<Column> columns = sweep_columns(design);

  // The journal beside the output records finished cases; it is read back to resume.
  const std::string journal = a.out + ".journal";
  check_output_target(a.out, a.force);
  struct stat st {};
  const bool have_journal = ::lstat(journal.c_str(), &st) == 0;
  if (have_journal && !S_ISREG(st.st_mode)) throw InputError(journal, "journal", "exists and is not a regular file");
  SweepOptions o;
  o.threads = a.threads;
  o.shard = shard;
  o.max_new_cases = a.limit;
  const std::string fingerprint = sweep_fingerprint(sc, design, shard);
  std::size_t valid = 0;
  if (have_journal && !a.force) o.done = parse_journal(read_file(journal, "--out"), columns, fingerprint, journal, &valid);
  if (have_journal && a.force && ::unlink(journal.c_str()) != 0) throw InputError(journal, "journal", "cannot be removed");
  const bool resume = have_journal && !a.force;

  int fd = -1;
  if (resume) {
    fd = ::open(journal.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0 || ::ftruncate(fd, static_cast<off_t>(valid)) != 0 || ::lseek(fd, 0, SEEK_END) < 0)
      throw OutputError(journal, std::string("cannot be reopened: ") + std::strerror(errno));
  } else {
    fd = ::open(journal.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) throw InputError(journal, "journal", std::string("cannot be created: ") + std::strerror(errno));
    write_all(fd, journal_header(fingerprint), journal);
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  o.on_row = [&](std::size_t i, const Row& r) { write_all(fd, journal_line(fingerprint, i, r), journal); };
  ProgressBar progress(!a.quiet && progress_on_terminal(), "cases");
  o.progress = [&](std::size_t done, std::size_t total) { progress(done, total); };

  SweepTable t = run_sweep(sc, design, o);
  // The scene before any case's parameters; the command line names the design (doc/sweeps.md, "Provenance").
  t.provenance = provenance_json(sc, solver_settings_json(simulation_options(sc))).dump();
  const std::size_t total = shard_size(design.size(), shard);
  if (t.rows.size() < total) {
    if (!a.quiet)
      std::fprintf(stderr, "clunk sweep: stopped at --limit with %zu of %zu cases done (%s); run again to continue\n",
                   t.rows.size(), total, journal.c_str());
    return 0;
  }
  write_table(t, a.out, format, a.force);
  if (::unlink(journal.c_str()) != 0) throw OutputError(journal, std::string("cannot be removed: ") + std::strerror(errno));
  std::size_t errors = 0;
  const std::size_t error_col = 1 + design.paths.size();
  for (const Row& r : t.rows) errors += std::holds_alternative<std::string>(r[error_col]) ? 1 : 0;
  if (!a.quiet) std::printf("wrote %s: %zu cases, %zu with an error\n", a.out.c_str(), t.rows.size(), errors);
  return 0;
}

int run_merge_command(const SweepArgs& a) {
  for (const char* f : {"--grid", "--lhs", "--random", "--cases", "--samples", "--seed", "--shard", "--scene", "--set", "--threads", "--limit"})
    if (a.app->count(f)) throw InputError(f, "merge", "does not apply to clunk sweep merge");
  if (a.out.empty()) throw InputError("--out", "out", "is required (the merged table)");
  if (a.inputs.empty()) throw InputError("merge", "shards", "give the shard tables to merge");
  const std::string format = output_format(a.format, a.out);
  check_format(format);
  check_output_target(a.out, a.force);
  std::vector<SweepTable> tables;
  for (const std::string& in : a.inputs) {
    const std::string f = format_from_extension(in);
    if (f.empty()) throw InputError(in, "format", "cannot tell the format from the extension (.csv, .jsonl, .h5)");
    tables.push_back(parse_table(read_file(in, "merge"), f, in));
  }
  SweepTable merged = merge_tables(tables, a.inputs);
  if (!merged.provenance.empty()) {  // the shards' provenance, with this merge's command line
    nlohmann::json p = nlohmann::json::parse(merged.provenance);
    p["command_line"] = command_line();
    merged.provenance = p.dump();
  }
  write_table(merged, a.out, format, a.force);
  if (!a.quiet) std::printf("wrote %s: %zu cases from %zu shards\n", a.out.c_str(), merged.rows.size(), tables.size());
  return 0;
}

}  // namespace

Command register_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand("sweep", "Sweep scene parameters: one row of outputs per case (CSV, JSON lines, HDF5)");
  a->app = sub;
  add_scene_options(*sub, a->scene);  // --set is applied to the scene before any case's parameters
  sub->add_option("--grid", a->grid, "Grid axis PATH=a:b:n or PATH=v1,v2,... (repeatable; the first varies slowest)");
  sub->add_option("--lhs", a->lhs, "Latin hypercube range PATH=a:b (repeatable; with --samples, --seed)");
  sub->add_option("--random", a->random, "Uniform random range PATH=a:b (repeatable; with --samples, --seed)");
  sub->add_option("--cases", a->cases, "CSV of cases: a header of parameter paths, one line of values per case");
  sub->add_option("--samples", a->samples, "Number of sampled cases")->check(CLI::Range(std::size_t{1}, std::size_t{1} << 40));
  sub->add_option("--seed", a->seed, "Seed of std::mt19937_64 for --lhs/--random (default 1)");
  sub->add_option("--out", a->out, "The table: .csv, .jsonl or .h5 (the format by extension unless --format)");
  sub->add_option("--format", a->format, "csv, jsonl or hdf5")->check(CLI::IsMember({"csv", "jsonl", "hdf5"}));
  sub->add_option("--threads", a->threads, "Threads (the table is the same for any count)")->check(CLI::Range(1, 256));
  sub->add_option("--shard", a->shard, "Run shard i of N (0 <= i < N): cases i, i+N, i+2N, ...");
  sub->add_option("--limit", a->limit, "Compute at most this many new cases, then stop (resumable)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 40));
  sub->add_flag("--force", a->force, "Replace an existing table and start over (discarding a journal)");
  sub->add_flag("--quiet", a->quiet, "No progress bar and no summary line");
  CLI::App* merge = sub->add_subcommand("merge", "Join shard tables into the table of one run");
  a->merge = merge;
  merge->add_option("shards", a->inputs, "Shard tables (.csv, .jsonl, .h5)")->check(CLI::ExistingFile);
  merge->add_option("--out", a->out, "The merged table (.csv, .jsonl or .h5)");
  merge->add_option("--format", a->format, "csv, jsonl or hdf5")->check(CLI::IsMember({"csv", "jsonl", "hdf5"}));
  merge->add_flag("--force", a->force, "Replace an existing table");
  merge->add_flag("--quiet", a->quiet, "No summary line");
  return {sub, [a] { return a->merge->parsed() ? run_merge_command(*a) : run_sweep_command(*a); }};
}

}  // namespace clunk::cli
