// Sweep tables as HDF5 (Debian's libhdf5, C API): one 1-D dataset per column in the root group, named as
// the column, plus a root attribute `columns` (variable-length strings) giving the column order. Integers
// are int64 (missing: -1), reals float64 (missing: NaN), text variable-length UTF-8 strings (missing: "").
// Object timestamps are off, so the same table gives the same bytes. Built only when CMake finds HDF5
// (CLUNK_HAVE_HDF5); otherwise these throw InputError.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "clunk/sweeps/sweep.hpp"

namespace clunk {

bool hdf5_available();
/// The bytes of an HDF5 file holding the table (built in memory with the core driver).
std::string hdf5_table_image(const SweepTable& table);
/// The bytes of an HDF5 file with one group per (name, table), each laid out as hdf5_table_image's root,
/// and scalar string attributes on the root (the provenance of doc/outputs.md).
std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>& groups,
                              const std::vector<std::pair<std::string, std::string>>& attributes);
/// Reads such a file's bytes back; InputError naming `source` for a file that is not one.
SweepTable hdf5_table_read(std::string_view bytes, const std::string& source);

}  // namespace clunk
