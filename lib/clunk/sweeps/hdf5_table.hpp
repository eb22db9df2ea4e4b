// Sweep tables as HDF5 (Debian's libhdf5, C API): one 1-D dataset per column in the root group, named as
// the column, plus a root attribute `columns` (variable-length strings) giving the column order. Integers
// are int64 (missing: -1), reals float64 (missing: NaN), text variable-length UTF-8 strings (missing: "").
// Object timestamps are off, so the same table gives the same bytes. Built only when CMake finds HDF5
// (CLUNK_HAVE_HDF5); otherwise these throw InputError.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "clunk/sweeps/sweep.hpp"

namespace clunk {

bool hdf5_available();
/// For a program that owns the process (the command line), called before any other HDF5 use: libhdf5's
/// exit handler is switched off, so that a file whose close failed (a full disk) ends the process with
/// exit 3 and not in a crash of the handler. A library shares libhdf5 with its host (Python's h5py), so
/// clunk's library never does this itself.
void hdf5_no_exit_handler();
/// The bytes of an HDF5 file holding the table (built in memory with the core driver).
std::string hdf5_table_image(const SweepTable& table);
/// The bytes of an HDF5 file with one group per (name, table), each laid out as hdf5_table_image's root,
/// and scalar string attributes on the root (the provenance of doc/outputs.md).
std::string hdf5_groups_image(const std::vector<std::pair<std::string, SweepTable>>& groups,
                              const std::vector<std::pair<std::string, std::string>>& attributes);

namespace detail {
class Hdf5Out;
}

/// An HDF5 file written as it is produced, straight to disk: tables laid out as hdf5_table_image's root
/// (one 1-D dataset per column and the `columns` attribute), each at the root or in a group of its own,
/// and scalar string attributes on the root (the provenance of doc/outputs.md). The number of rows of a
/// table is given in advance and its rows are added one at a time through a buffer of kBlockRows rows, so
/// that memory does not grow with the file. Failures throw NumericalError ("HDF5: ... failed"); the file
/// is the caller's to remove then (AtomicFile).
class Hdf5Writer {
 public:
  static constexpr std::size_t kBlockRows = 4096;
  /// Creates `path` exclusively (O_CREAT | O_EXCL: never through a link, never over a file): InputError
  /// naming `shown` if it cannot be created, and then nothing was created.
  Hdf5Writer(const std::string& path, const std::string& shown);
  ~Hdf5Writer();
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  /// Ends the table before (checking that it got all its rows) and starts one of `rows` rows in group
  /// `group` ("" for the root). A real that is not finite is written as NaN, a missing integer as -1, a
  /// missing text as "" (hdf5_table_image's convention).
  void begin_table(const std::string& group, const std::vector<Column>& columns, std::size_t rows);
  /// One row of the current table: a cell per column, of the column's type or missing.
  void add_row(const Row& row);
  /// Scalar string attributes on the root.
  void add_attributes(const std::vector<std::pair<std::string, std::string>>& attributes);
  /// Ends the last table and closes the file, checking that everything reached it.
  void close();

 private:
  std::unique_ptr<detail::Hdf5Out> out_;
};

/// Reads such a file's bytes back; InputError naming `source` for a file that is not one.
SweepTable hdf5_table_read(std::string_view bytes, const std::string& source);

}  // namespace clunk
