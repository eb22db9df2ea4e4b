// Parameter sweeps: a design of cases over scene parameter paths, each case simulated
// exactly and reduced to one row of a tidy table (doc/sweeps.md).
//
// A design is a list of parameter paths (lib/clunk/scene/parameters.hpp) and, per case, one value for each.
// Designs come from a full grid (first axis slowest), seeded uniform random or Latin hypercube samples, or
// a CSV of cases. run_sweep simulates the cases on threads; every case has its own workspace, so each row
// depends only on the scene and its parameter values, never on the thread count or the order of work. A
// case that fails (parameters the scene refuses in combination, numerical trouble) has its message in the
// `error` column and empty metrics; the sweep goes on.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "clunk/scene/scene.hpp"

namespace clunk {

/// The most cases a design may hold (it is held in memory, as are the table's rows): a larger grid, sample
/// count or CSV of cases is refused (InputError) before it is built. A larger study is several designs.
constexpr std::size_t kMaxDesignCases = 1'000'000;

struct Design {
  std::vector<std::string> paths;          ///< parameter columns, in order
  std::vector<std::vector<double>> cases;  ///< cases[i][p]: value of paths[p] in case i
  std::size_t size() const { return cases.size(); }
};

/// One grid axis: `PATH=a:b:n` (n >= 1 values evenly from a to b, a and b included) or `PATH=v1,v2,...`.
struct GridAxis {
  std::string path;
  std::vector<double> values;
};
/// A sampling range `PATH=a:b` (a < b).
struct SampleRange {
  std::string path;
  double lo = 0.0, hi = 0.0;
};

/// Parsers of the command-line specs; InputError(flag, spec, reason) for a malformed one.
GridAxis parse_grid_axis(std::string_view spec, const std::string& flag);
SampleRange parse_sample_range(std::string_view spec, const std::string& flag);

/// The full grid, row-major: the first axis varies slowest. InputError for no axis or a repeated path.
Design grid_design(const std::vector<GridAxis>& axes);
/// `samples` uniform random cases in the ranges, from std::mt19937_64(seed) (algorithm in doc/sweeps.md).
Design random_design(const std::vector<SampleRange>& ranges, std::size_t samples, std::uint64_t seed);
/// A Latin hypercube of `samples` cases in the ranges, from std::mt19937_64(seed) (doc/sweeps.md).
Design lhs_design(const std::vector<SampleRange>& ranges, std::size_t samples, std::uint64_t seed);
/// A CSV of cases: a header of parameter paths, then one line of numbers per case. Lines starting with '#'
/// and blank lines are skipped; a UTF-8 byte order mark at the start and CRLF line ends are accepted.
Design parse_design_csv(std::string_view text, const std::string& source);
Design load_design_csv(const std::string& path);

/// Checks a design against a scene: every path exists and every value, assigned alone, is one the scene
/// accepts (a negative clearance is refused here, before anything runs). InputError naming `source`.
/// A path's values are checked all when it has at most kValidatedValues distinct ones; above that its
/// smallest, its largest and kValidatedValues - 2 evenly spread between them (the scene's checks of one
/// value are bounds, so the smallest and largest decide them). A value refused that is missed fails only
/// its own case (its error column), as values refused together do.
constexpr std::size_t kValidatedValues = 2000;
void validate_design(const Scene& scene, const Design& design, const std::string& source);

/// Shard `index` of `count` (0 <= index < count) takes cases index, index + count, index + 2 count, ...
struct Shard {
  std::size_t index = 0, count = 1;
  bool contains(std::size_t case_index) const { return case_index % count == index; }
};
/// "i/N"; InputError(flag, spec, reason) unless 0 <= i < N.
Shard parse_shard(std::string_view spec, const std::string& flag);

// ---- the table ----

enum class ColumnType { integer, real, text };
struct Column {
  std::string name;
  ColumnType type;
};
/// A cell: missing, integer, real or text. A non-finite real is written as missing in every format.
using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;  ///< monostate: missing
using Row = std::vector<Cell>;

/// Which sweep a table is of (doc/sweeps.md, "Identity"): the design's fingerprint (design_fingerprint),
/// the shard and the design's size, so that the table's cases are shard.index, + shard.count, ... below
/// design_cases. Written with every table (CSV `# sweep:` line, in the JSON-lines provenance line, HDF5
/// root attribute `sweep`) with the SHA-256 of the rows, and checked by parse_table and merge_tables.
struct SweepIdentity {
  std::string design_sha256;  ///< empty: none recorded
  Shard shard;
  std::size_t design_cases = 0;
};

struct SweepTable {
  std::vector<Column> columns;
  std::vector<Row> rows;  ///< ascending by the `case` column (column 0)
  /// What produced the table (doc/sweeps.md, "Provenance"): a JSON object as compact text with the keys of
  /// doc/outputs.md (clunk_version, git_commit, command_line, scene_source, scene_sha256, solver,
  /// scene_toml), or empty. Written ahead of the rows and read back by parse_table; no row depends on it.
  std::string provenance;
  SweepIdentity identity;  ///< set by run_sweep, parse_table and merge_tables
};

/// The type of a column from its name (parameter paths and metric columns are real).
ColumnType column_type(const std::string& name);
/// Columns of a sweep's table: case, the parameter paths, error, then the outputs (doc/sweeps.md).
std::vector<Column> sweep_columns(const Design& design);

/// The row of case `index`: never throws for trouble in the case (it goes into the error column).
Row run_sweep_case(const Scene& scene, const Design& design, std::size_t index);

struct SweepOptions {
  int threads = 1;
  Shard shard;
  /// Rows already computed (a resumed sweep), by case index: used as they are, not recomputed.
  std::map<std::size_t, Row> done;
  /// Called for each newly computed row, one call at a time (under a lock), in completion order.
  std::function<void(std::size_t index, const Row& row)> on_row;
  /// Called after each case (computed or reused) with the count done and the shard's total, under the lock.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Compute at most this many new cases, then stop (0: no limit); the table then holds fewer rows than
  /// shard_size() and the sweep is resumed by passing its rows as `done`.
  std::size_t max_new_cases = 0;
};

/// Cases of an n-case design in the shard.
std::size_t shard_size(std::size_t n, const Shard& shard);

/// Runs the shard's cases of the design (validated first: InputError as validate_design, source "design").
SweepTable run_sweep(const Scene& scene, const Design& design, const SweepOptions& options);

// ---- formats ----

/// CSV: header, then one line per row; reals in the shortest form that reads back as the same double
/// (append_shortest; NaN empty), text quoted when it holds a comma, quote or line break (RFC 4180).
std::string table_csv_header(const std::vector<Column>& columns);
std::string table_csv_row(const std::vector<Column>& columns, const Row& row);
/// JSON lines: one object per row, keys in column order, missing values null.
std::string table_jsonl_row(const std::vector<Column>& columns, const Row& row);
/// The whole table in a format ("csv", "jsonl" or "hdf5": an HDF5 file image, one dataset per column,
/// where HDF5 support is built; see doc/sweeps.md). InputError for an unknown format.
std::string format_table(const SweepTable& table, const std::string& format);
/// The same bytes handed to `sink` a piece at a time (a row at a time in csv and jsonl), so that the
/// whole text never exists at once.
void stream_table(const SweepTable& table, const std::string& format, const std::function<void(std::string_view)>& sink);
/// The provenance (a JSON object's text) as CSV comment lines (doc/outputs.md, "Provenance"): "# key: value"
/// for clunk_version, git_commit, command_line, scene_source, scene_sha256, solver (the non-strings and
/// scene_source as compact JSON), then the scene text as lines "# scene_toml| LINE". "" for "".
std::string provenance_comment_text(const std::string& provenance);
/// Back from such lines (each with its '\n') to the compact JSON text; InputError naming `source` for a
/// line that is not one of them.
std::string provenance_from_comment_text(std::string_view lines, const std::string& source);
/// The provenance as HDF5 root attributes (name, text): strings as they are, command_line and solver as JSON.
std::vector<std::pair<std::string, std::string>> provenance_attribute_pairs(const std::string& provenance);
/// "csv", "jsonl" or "hdf5" from a file name (.csv, .jsonl/.ndjson, .h5/.hdf5), or "" if none fits.
std::string format_from_extension(const std::string& path);
/// Whether this build writes HDF5.
bool have_hdf5();

/// The SHA-256 of the table's rows: of its CSV header and rows (table_csv_header, table_csv_row), whatever
/// the format it is stored in.
std::string rows_sha256(const SweepTable& table);
/// The identity as written: {"design_sha256", "cases" (the design's size), "shard": "i/N", "rows_sha256"} (compact JSON).
std::string identity_json(const SweepTable& table);
/// Reads that JSON back into table->identity, checking rows_sha256 against the table's rows: InputError
/// naming `source` for a malformed identity or rows that differ from those written (an edited table).
void check_identity_json(std::string_view json, SweepTable* table, const std::string& source);

/// The offset of the first byte of `text` that is not part of valid UTF-8 (no overlong form, no surrogate,
/// nothing above U+10FFFF), or std::string_view::npos if it is all valid.
std::size_t invalid_utf8_at(std::string_view text);

/// Reads a table written by format_table (csv or jsonl; hdf5 where built). InputError naming `source`.
/// A UTF-8 byte order mark at the start and CRLF line ends are accepted; text that is not UTF-8 is refused.
SweepTable parse_table(std::string_view bytes, const std::string& format, const std::string& source);
/// Joins shard tables: each with its identity, all of one design (the same design_sha256, shard count and
/// design size), every shard i/N once, each holding exactly its cases; the same columns, the same
/// provenance but for command_line (one scene, solver and build). The result's provenance is the shards'
/// without command_line (the caller records its own), its identity shard 0/1.
SweepTable merge_tables(const std::vector<SweepTable>& shards, const std::vector<std::string>& sources);

// ---- resume journal ----

/// The SHA-256 of everything a row of the design depends on: the clunk build (version, git commit), the
/// whole effective scene as canonical TOML (scene_to_toml: every value, name and switch, hence the solver
/// settings derived from it), the design's paths and every case's values (doc/sweeps.md, "Identity").
std::string design_fingerprint(const Scene& scene, const Design& design);
/// The fingerprint a journal must match to be resumed: design_fingerprint and the shard.
std::string sweep_fingerprint(const Scene& scene, const Design& design, const Shard& shard);
/// First line of a journal.
std::string journal_header(const std::string& fingerprint);
/// One journal line: {"case":i,"row":[...],"sha256":"..."} and '\n', the checksum of the text before it
/// and of the journal's fingerprint (a line of another journal does not check).
std::string journal_line(const std::string& fingerprint, std::size_t index, const Row& row);
/// Reads a journal: the rows of complete lines (a torn last line is ignored; *valid_bytes is the length
/// of the complete part). InputError naming `source` if the header's fingerprint differs ("the journal
/// belongs to another sweep"), a line's checksum fails, its case differs from its row's, or a case is
/// there twice.
std::map<std::size_t, Row> parse_journal(std::string_view text, const std::vector<Column>& columns,
                                         const std::string& fingerprint, const std::string& source,
                                         std::size_t* valid_bytes = nullptr);

}  // namespace clunk
