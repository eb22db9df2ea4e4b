#include "clunk/sweeps/hdf5_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <utility>

#include "clunk/errors.hpp"

#ifdef CLUNK_HAVE_HDF5
#include <hdf5.h>
#include <nlohmann/json.hpp>
#endif

namespace clunk {

#ifndef CLUNK_HAVE_HDF5

namespace detail {
class Hdf5Out {};
}  // namespace detail

namespace {
InputError no_hdf5() { return InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)"); }
}  // namespace

bool hdf5_available() { return false; }
void hdf5_no_exit_handler() {}
std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>&,
                              const std::vector<std::pair<std::string, std::string>>&) {
  throw no_hdf5();
}
std::string hdf5_table_image(const SweepTable&) { throw no_hdf5(); }
Hdf5Writer::Hdf5Writer(const std::string&, const std::string&) { throw no_hdf5(); }
Hdf5Writer::~Hdf5Writer() = default;
void Hdf5Writer::begin_table(const std::string&, const std::vector<Column>&, std::size_t) { throw no_hdf5(); }
void Hdf5Writer::add_row(const Row&) { throw no_hdf5(); }
void Hdf5Writer::add_attributes(const std::vector<std::pair<std::string, std::string>>&) { throw no_hdf5(); }
void Hdf5Writer::close() { throw no_hdf5(); }
SweepTable hdf5_table_read(std::string_view, const std::string& source) {
  throw InputError(source, "format", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
}

#else

namespace {

// Closes an HDF5 handle on scope exit.
struct H {
  hid_t id;
  herr_t (*close)(hid_t);
  H(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H() {
    if (id >= 0) close(id);
  }
  H(H&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  operator hid_t() const { return id; }
};

// Before any other call into libhdf5: no error stack printed (each call is checked).
void start_library() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void check(bool ok, const char* what) {
  if (!ok) throw NumericalError(std::string("HDF5: ") + what + " failed");
}

H string_type() {
  H t(H5Tcopy(H5T_C_S1), H5Tclose);
  check(t >= 0 && H5Tset_size(t, H5T_VARIABLE) >= 0 && H5Tset_cset(t, H5T_CSET_UTF8) >= 0, "string type");
  return H(H5Tcopy(t), H5Tclose);
}

H property_list(hid_t cls, const char* what) {
  H p(H5Pcreate(cls), H5Pclose);
  check(p >= 0 && (cls == H5P_FILE_ACCESS || H5Pset_obj_track_times(p, false) >= 0), what);  // no timestamps
  return p;
}

}  // namespace

bool hdf5_available() { return true; }

// A file whose close failed (its flush met a full disk or a file-size limit) keeps its id, which nothing can
// close; libhdf5 1.10's exit handler closes it again and dereferences the half-closed file (SIGSEGV). Every
// id that can be closed is closed where it goes out of scope (H); such a file's memory goes with the
// process. H5dont_atexit only sets a flag read when the library starts, so this must come first.
void hdf5_no_exit_handler() { H5dont_atexit(); }

namespace detail {

// An open HDF5 file and the table being filled in it: a column's rows are gathered into a block, and each
// full block is written into the column's dataset (of the table's whole length) as a hyperslab.
class Hdf5Out {
 public:
  // `fapl`: the file access properties (the sec2 default for a file on disk, the core driver for an image).
  Hdf5Out(const std::string& name, unsigned flags, H fapl)
      : fapl_(std::move(fapl)), fcpl_(property_list(H5P_FILE_CREATE, "file creation properties")),
        dcpl_(property_list(H5P_DATASET_CREATE, "dataset properties")), str_(string_type()),
        file_(H5Fcreate(name.c_str(), flags, fcpl_, fapl_), H5Fclose) {}  // the file last: nothing can fail after it

  bool created() const { return file_ >= 0; }
  hid_t file() const { return file_; }

  void begin_table(const std::string& group, const std::vector<Column>& columns, std::size_t rows) {
    end_table();
    if (!group.empty()) {
      H gcpl = property_list(H5P_GROUP_CREATE, "group properties");
      group_.emplace(H5Gcreate2(file_, group.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose);
      check(*group_ >= 0, "creating a group");
    }
    const hid_t loc = group_ ? hid_t{*group_} : hid_t{file_};
    rows_ = rows;
    space_.emplace(H5Screate_simple(1, &rows_, nullptr), H5Sclose);
    check(*space_ >= 0, "creating a dataspace");
    for (const Column& col : columns) {
      const hid_t type = col.type == ColumnType::integer ? H5T_STD_I64LE : col.type == ColumnType::real ? H5T_IEEE_F64LE : hid_t{str_};
      H ds(H5Dcreate2(loc, col.name.c_str(), type, *space_, H5P_DEFAULT, dcpl_, H5P_DEFAULT), H5Dclose);
      check(ds >= 0, "creating a dataset");
      columns_.push_back({col.type, std::move(ds), {}, {}, {}});
    }
    const hsize_t nc = columns.size();
    H aspace(H5Screate_simple(1, &nc, nullptr), H5Sclose);
    std::vector<const char*> names;
    for (const Column& col : columns) names.push_back(col.name.c_str());
    H attr(H5Acreate2(loc, "columns", str_, aspace, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(attr >= 0 && H5Awrite(attr, str_, names.data()) >= 0, "writing the columns attribute");
  }

  void add_row(const Row& row) {
    check(row.size() == columns_.size() && written_ + pending_ < rows_, "adding a row (wrong size, or more rows than declared)");
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      Col& col = columns_[c];
      if (col.type == ColumnType::integer) {
        const auto* x = std::get_if<std::int64_t>(&row[c]);
        col.ints.push_back(x ? *x : -1);
      } else if (col.type == ColumnType::real) {
        const auto* x = std::get_if<double>(&row[c]);
        col.reals.push_back(x && std::isfinite(*x) ? *x : std::numeric_limits<double>::quiet_NaN());
      } else {
        const auto* x = std::get_if<std::string>(&row[c]);
        col.texts.push_back(x ? *x : std::string());
      }
    }
    if (++pending_ == Hdf5Writer::kBlockRows) write_block();
  }

  void add_attributes(const std::vector<std::pair<std::string, std::string>>& attributes) {
    H scalar(H5Screate(H5S_SCALAR), H5Sclose);
    for (const auto& [name, value] : attributes) {
      const char* text = value.c_str();
      H attr(H5Acreate2(file_, name.c_str(), str_, scalar, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      check(attr >= 0 && H5Awrite(attr, str_, &text) >= 0, "writing an attribute");
    }
  }

  // Writes the last block and closes the table's datasets and group.
  void end_table() {
    write_block();
    check(written_ == rows_, "ending a table (fewer rows than declared)");
    columns_.clear();
    space_.reset();
    group_.reset();
    rows_ = written_ = 0;
  }

  // Closes the file (checked): every object in it is closed first, so that this really closes it.
  void close() {
    end_table();
    check(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0, "flushing the file");
    check(H5Fclose(std::exchange(file_.id, -1)) >= 0, "closing the file");
  }

  // The bytes of an in-memory (core driver) file, once every table has ended.
  std::string image() {
    end_table();
    check(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0, "flushing the file image");
    const ssize_t size = H5Fget_file_image(file_, nullptr, 0);
    check(size > 0, "sizing the file image");
    std::string bytes(static_cast<std::size_t>(size), '\0');
    check(H5Fget_file_image(file_, bytes.data(), bytes.size()) == size, "copying the file image");
    return bytes;
  }

 private:
  struct Col {
    ColumnType type;
    H ds;
    std::vector<std::int64_t> ints;
    std::vector<double> reals;
    std::vector<std::string> texts;
  };

  void write_block() {
    if (pending_ == 0) return;
    const hsize_t start = written_, count = pending_;
    H mem(H5Screate_simple(1, &count, nullptr), H5Sclose);
    check(mem >= 0 && H5Sselect_hyperslab(*space_, H5S_SELECT_SET, &start, nullptr, &count, nullptr) >= 0, "selecting rows");
    for (Col& col : columns_) {
      herr_t ok = -1;
      if (col.type == ColumnType::integer) {
        ok = H5Dwrite(col.ds, H5T_NATIVE_INT64, mem, *space_, H5P_DEFAULT, col.ints.data());
        col.ints.clear();
      } else if (col.type == ColumnType::real) {
        ok = H5Dwrite(col.ds, H5T_NATIVE_DOUBLE, mem, *space_, H5P_DEFAULT, col.reals.data());
        col.reals.clear();
      } else {
        std::vector<const char*> v;
        for (const std::string& s : col.texts) v.push_back(s.c_str());
        ok = H5Dwrite(col.ds, str_, mem, *space_, H5P_DEFAULT, v.data());
        col.texts.clear();
      }
      check(ok >= 0, "writing a dataset");
    }
    written_ += pending_;
    pending_ = 0;
  }

  H fapl_, fcpl_, dcpl_, str_, file_;
  std::optional<H> group_, space_;
  std::vector<Col> columns_;
  hsize_t rows_ = 0, written_ = 0, pending_ = 0;
};

}  // namespace detail

namespace {

using detail::Hdf5Out;

// An in-memory file (core driver, no timestamps): `fill` writes into it; returns its bytes.
template <class Fill>
std::string file_image(Fill fill) {
  start_library();
  H fapl = property_list(H5P_FILE_ACCESS, "file access properties");
  check(H5Pset_fapl_core(fapl, 1 << 16, 0) >= 0, "core driver");
  Hdf5Out out("clunk-sweep.h5", H5F_ACC_TRUNC, std::move(fapl));
  check(out.created(), "creating the file image");
  fill(out);
  return out.image();
}

void add_table(Hdf5Out& out, const std::string& group, const SweepTable& t) {
  out.begin_table(group, t.columns, t.rows.size());
  for (const Row& r : t.rows) out.add_row(r);
}

// A scalar string attribute of the root, "" if there is none.
std::string read_string_attribute(hid_t file, hid_t str, const char* name) {
  if (H5Aexists(file, name) <= 0) return {};
  H attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  char* text = nullptr;
  if (attr < 0 || H5Aread(attr, str, &text) < 0) return {};
  std::string v = text ? text : "";
  H scalar(H5Screate(H5S_SCALAR), H5Sclose);
  H5Dvlen_reclaim(str, scalar, H5P_DEFAULT, &text);
  return invalid_utf8_at(v) == std::string_view::npos ? v : std::string();
}

// The provenance attributes of provenance_attribute_pairs read back as the JSON text (empty if none).
std::string read_provenance(hid_t file, hid_t str, const std::string& source) {
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  for (const char* k : {"clunk_version", "git_commit", "command_line", "scene_source", "scene_sha256", "solver", "scene_toml"}) {
    if (H5Aexists(file, k) <= 0) continue;
    H attr(H5Aopen(file, k, H5P_DEFAULT), H5Aclose);
    char* text = nullptr;
    if (attr < 0 || H5Aread(attr, str, &text) < 0) continue;
    const std::string v = text ? text : "";
    H scalar(H5Screate(H5S_SCALAR), H5Sclose);
    H5Dvlen_reclaim(str, scalar, H5P_DEFAULT, &text);
    if (invalid_utf8_at(v) != std::string_view::npos) throw InputError(source, k, "is not valid UTF-8");
    const bool json = std::string_view(k) == "command_line" || std::string_view(k) == "solver";
    const auto parsed = json ? nlohmann::ordered_json::parse(v, nullptr, false) : nlohmann::ordered_json(v);
    p[k] = parsed.is_discarded() ? nlohmann::ordered_json(v) : parsed;
  }
  return p.empty() ? std::string() : p.dump();
}


}  // namespace

std::string hdf5_table_image(const SweepTable& t) {
  return file_image([&](Hdf5Out& out) {
    add_table(out, "", t);
    auto attributes = provenance_attribute_pairs(t.provenance);
    if (!t.identity.design_sha256.empty()) attributes.emplace_back("sweep", identity_json(t));
    out.add_attributes(attributes);
  });
}

std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>& groups,
                              const std::vector<std::pair<std::string, std::string>>& attributes) {
  return file_image([&](Hdf5Out& out) {
    for (const auto& [name, table] : groups) add_table(out, name, table);
    out.add_attributes(attributes);
  });
}

Hdf5Writer::Hdf5Writer(const std::string& path, const std::string& shown) {
  start_library();
  H fapl = property_list(H5P_FILE_ACCESS, "file access properties");
  errno = 0;
  out_ = std::make_unique<Hdf5Out>(path, H5F_ACC_EXCL, std::move(fapl));
  const int why = errno;  // the failed open(2)'s, when that is what failed
  if (!out_->created())
    throw InputError(shown, "output", why ? std::string("cannot be written: ") + std::strerror(why) : std::string("cannot be created as an HDF5 file"));
}

Hdf5Writer::~Hdf5Writer() = default;

void Hdf5Writer::begin_table(const std::string& group, const std::vector<Column>& columns, std::size_t rows) {
  out_->begin_table(group, columns, rows);
}

void Hdf5Writer::add_row(const Row& row) { out_->add_row(row); }

void Hdf5Writer::add_attributes(const std::vector<std::pair<std::string, std::string>>& attributes) {
  out_->add_attributes(attributes);
}

void Hdf5Writer::close() { out_->close(); }

SweepTable hdf5_table_read(std::string_view bytes, const std::string& source) {
  start_library();
  const auto fail = [&](const std::string& field, const std::string& why) { return InputError(source, field, why); };
  std::string copy(bytes);  // the core driver may write to its image
  H fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(fapl >= 0 && H5Pset_fapl_core(fapl, 1 << 16, 0) >= 0 && H5Pset_file_image(fapl, copy.data(), copy.size()) >= 0,
        "core driver");
  H file(H5Fopen("clunk-sweep.h5", H5F_ACC_RDONLY, fapl), H5Fclose);
  if (file < 0) throw fail("file", "is not an HDF5 file");
  H attr(H5Aopen(file, "columns", H5P_DEFAULT), H5Aclose);
  if (attr < 0) throw fail("columns", "no root attribute 'columns': not a clunk sweep table");
  H aspace(H5Aget_space(attr), H5Sclose);
  hsize_t nc = 0;
  H5Sget_simple_extent_dims(aspace, &nc, nullptr);
  H str = string_type();
  std::vector<char*> names(nc, nullptr);
  if (H5Aread(attr, str, names.data()) < 0) throw fail("columns", "cannot be read");
  SweepTable t;
  t.provenance = read_provenance(file, str, source);
  for (char* s : names) t.columns.push_back({s ? s : "", column_type(s ? s : "")});
  H5Dvlen_reclaim(str, aspace, H5P_DEFAULT, names.data());
  for (const Column& col : t.columns)
    if (invalid_utf8_at(col.name) != std::string_view::npos) throw fail("columns", "a column name is not valid UTF-8");
  hsize_t n = 0;
  bool first = true;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const Column& col = t.columns[c];
    H ds(H5Dopen2(file, col.name.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds < 0) throw fail(col.name, "no such dataset");
    H space(H5Dget_space(ds), H5Sclose);
    hsize_t len = 0;
    if (H5Sget_simple_extent_ndims(space) != 1) throw fail(col.name, "is not one-dimensional");
    H5Sget_simple_extent_dims(space, &len, nullptr);
    if (first) n = len, t.rows.assign(n, Row(t.columns.size())), first = false;
    if (len != n) throw fail(col.name, "has a different length from column " + t.columns[0].name);
    if (col.type == ColumnType::integer) {
      std::vector<std::int64_t> v(n);
      if (H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) throw fail(col.name, "cannot be read as integers");
      for (std::size_t r = 0; r < n; ++r) t.rows[r][c] = v[r] < 0 ? Cell{} : Cell{v[r]};
    } else if (col.type == ColumnType::real) {
      std::vector<double> v(n);
      if (H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) throw fail(col.name, "cannot be read as reals");
      for (std::size_t r = 0; r < n; ++r) t.rows[r][c] = std::isfinite(v[r]) ? Cell{v[r]} : Cell{};
    } else {
      std::vector<char*> v(n, nullptr);
      if (H5Dread(ds, str, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) throw fail(col.name, "cannot be read as text");
      for (std::size_t r = 0; r < n; ++r) t.rows[r][c] = v[r] && *v[r] ? Cell{std::string(v[r])} : Cell{};
      H5Dvlen_reclaim(str, space, H5P_DEFAULT, v.data());
      for (std::size_t r = 0; r < n; ++r)
        if (const auto* text = std::get_if<std::string>(&t.rows[r][c]); text && invalid_utf8_at(*text) != std::string_view::npos)
          throw fail(col.name, "row " + std::to_string(r) + " is not valid UTF-8");
    }
  }
  if (t.columns.empty() || t.columns[0].name != "case") throw fail("case", "the first column must be 'case': not a clunk sweep table");
  for (const Row& r : t.rows)
    if (!std::holds_alternative<std::int64_t>(r[0])) throw fail("case", "every row needs a case index >= 0");
  const std::string identity = read_string_attribute(file, str, "sweep");
  if (!identity.empty()) check_identity_json(identity, &t, source);
  return t;
}

#endif

}  // namespace clunk
