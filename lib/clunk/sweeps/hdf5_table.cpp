#include "clunk/sweeps/hdf5_table.hpp"

#include <cmath>
#include <limits>

#include "clunk/errors.hpp"

#ifdef CLUNK_HAVE_HDF5
#include <hdf5.h>
#include <nlohmann/json.hpp>
#endif

namespace clunk {

#ifndef CLUNK_HAVE_HDF5

bool hdf5_available() { return false; }
std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>&,
                              const std::vector<std::pair<std::string, std::string>>&) {
  throw InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
}
std::string hdf5_table_image(const SweepTable&) {
  throw InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
}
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
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  operator hid_t() const { return id; }
};

void check(bool ok, const char* what) {
  if (!ok) throw NumericalError(std::string("HDF5: ") + what + " failed");
}

H string_type() {
  H t(H5Tcopy(H5T_C_S1), H5Tclose);
  check(t >= 0 && H5Tset_size(t, H5T_VARIABLE) >= 0 && H5Tset_cset(t, H5T_CSET_UTF8) >= 0, "string type");
  return H(H5Tcopy(t), H5Tclose);
}

}  // namespace

bool hdf5_available() { return true; }

namespace {

// The datasets of a table and its `columns` attribute, in the group or file `loc`.
void write_table(hid_t loc, const SweepTable& t, hid_t dcpl, hid_t str) {
  const hsize_t n = t.rows.size();
  H space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const Column& col = t.columns[c];
    herr_t ok = -1;
    if (col.type == ColumnType::integer) {
      std::vector<std::int64_t> v(n, -1);
      for (std::size_t r = 0; r < n; ++r)
        if (const auto* x = std::get_if<std::int64_t>(&t.rows[r][c])) v[r] = *x;
      H ds(H5Dcreate2(loc, col.name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
      check(ds >= 0, "creating a dataset");
      ok = H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    } else if (col.type == ColumnType::real) {
      std::vector<double> v(n, std::numeric_limits<double>::quiet_NaN());
      for (std::size_t r = 0; r < n; ++r)
        if (const auto* x = std::get_if<double>(&t.rows[r][c]); x && std::isfinite(*x)) v[r] = *x;
      H ds(H5Dcreate2(loc, col.name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
      check(ds >= 0, "creating a dataset");
      ok = H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    } else {
      std::vector<const char*> v(n, "");
      for (std::size_t r = 0; r < n; ++r)
        if (const auto* x = std::get_if<std::string>(&t.rows[r][c])) v[r] = x->c_str();
      H ds(H5Dcreate2(loc, col.name.c_str(), str, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
      check(ds >= 0, "creating a dataset");
      ok = H5Dwrite(ds, str, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
    check(ok >= 0, "writing a dataset");
  }
  const hsize_t nc = t.columns.size();
  H aspace(H5Screate_simple(1, &nc, nullptr), H5Sclose);
  std::vector<const char*> names;
  for (const Column& col : t.columns) names.push_back(col.name.c_str());
  H attr(H5Acreate2(loc, "columns", str, aspace, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  check(attr >= 0 && H5Awrite(attr, str, names.data()) >= 0, "writing the columns attribute");
}

// An in-memory file (core driver, no timestamps); `fill` writes into it; returns its bytes.
template <class Fill>
std::string file_image(Fill fill) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(fapl >= 0 && H5Pset_fapl_core(fapl, 1 << 16, 0) >= 0, "core driver");
  H fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  check(fcpl >= 0 && H5Pset_obj_track_times(fcpl, false) >= 0, "file creation properties");
  H file(H5Fcreate("clunk-sweep.h5", H5F_ACC_TRUNC, fcpl, fapl), H5Fclose);
  check(file >= 0, "creating the file image");
  H dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check(dcpl >= 0 && H5Pset_obj_track_times(dcpl, false) >= 0, "dataset properties");
  H str = string_type();
  fill(file, dcpl, str);
  check(H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0, "flushing the file image");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  check(size > 0, "sizing the file image");
  std::string image(static_cast<std::size_t>(size), '\0');
  check(H5Fget_file_image(file, image.data(), image.size()) == size, "copying the file image");
  return image;
}

// Scalar string attributes on `loc`.
void write_attributes(hid_t loc, hid_t str, const std::vector<std::pair<std::string, std::string>>& attributes) {
  H scalar(H5Screate(H5S_SCALAR), H5Sclose);
  for (const auto& [name, value] : attributes) {
    const char* text = value.c_str();
    H attr(H5Acreate2(loc, name.c_str(), str, scalar, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(attr >= 0 && H5Awrite(attr, str, &text) >= 0, "writing an attribute");
  }
}

// The provenance attributes of provenance_attribute_pairs read back as the JSON text (empty if none).
std::string read_provenance(hid_t file, hid_t str) {
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  for (const char* k : {"clunk_version", "git_commit", "command_line", "scene_source", "scene_sha256", "solver", "scene_toml"}) {
    if (H5Aexists(file, k) <= 0) continue;
    H attr(H5Aopen(file, k, H5P_DEFAULT), H5Aclose);
    char* text = nullptr;
    if (attr < 0 || H5Aread(attr, str, &text) < 0) continue;
    const std::string v = text ? text : "";
    H scalar(H5Screate(H5S_SCALAR), H5Sclose);
    H5Dvlen_reclaim(str, scalar, H5P_DEFAULT, &text);
    const bool json = std::string_view(k) == "command_line" || std::string_view(k) == "solver";
    const auto parsed = json ? nlohmann::ordered_json::parse(v, nullptr, false) : nlohmann::ordered_json(v);
    p[k] = parsed.is_discarded() ? nlohmann::ordered_json(v) : parsed;
  }
  return p.empty() ? std::string() : p.dump();
}

}  // namespace

std::string hdf5_table_image(const SweepTable& t) {
  return file_image([&](hid_t file, hid_t dcpl, hid_t str) {
    write_table(file, t, dcpl, str);
    write_attributes(file, str, provenance_attribute_pairs(t.provenance));
  });
}

std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>& groups,
                              const std::vector<std::pair<std::string, std::string>>& attributes) {
  return file_image([&](hid_t file, hid_t dcpl, hid_t str) {
    for (const auto& [name, table] : groups) {
      H gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
      check(gcpl >= 0 && H5Pset_obj_track_times(gcpl, false) >= 0, "group properties");
      H g(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose);
      check(g >= 0, "creating a group");
      write_table(g, table, dcpl, str);
    }
    write_attributes(file, str, attributes);
  });
}

SweepTable hdf5_table_read(std::string_view bytes, const std::string& source) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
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
  t.provenance = read_provenance(file, str);
  for (char* s : names) t.columns.push_back({s ? s : "", column_type(s ? s : "")});
  H5Dvlen_reclaim(str, aspace, H5P_DEFAULT, names.data());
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
    }
  }
  return t;
}

#endif

}  // namespace clunk
