#pragma once
/// \file Hdf5.hpp
/// A small RAII wrapper over the HDF5 C API (1.10+), shared by the run-file writer (host/) and
/// the run-file reader (analysis/). It covers what docs/format.md needs: files, groups,
/// scalar attributes (string, int64, double), fixed 1-D/2-D numeric datasets, a scalar string
/// dataset, and extendible chunked 1-D column datasets with `append` and `truncate`, optionally
/// compressed (shuffle + deflate, which every HDF5 reader built with zlib decodes, h5py included).
///
/// Every HDF5 call is checked; a failure throws gavel::Error naming the file, the object and
/// the operation, followed by the innermost message of HDF5's error stack, e.g.
///   gavel::hdf5: cannot open dataset 'catalog/energy_drop' in run.h5 (HDF5: object not found)
/// HDF5's own printing of its error stack is switched off inside the wrapper.
///
/// Element types: double, std::int32_t, std::int64_t. Reads convert from whatever numeric type
/// the file holds (HDF5 type conversion), so an int64 column can be read as double.
/// Strings are written as variable-length UTF-8 (h5py reads them as str); fixed-length strings
/// written by other tools are read too.
#include "core/Error.hpp"

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace gavel::hdf5 {

/// How an existing file is opened.
enum class Access { ReadOnly, ReadWrite };

/// Whether HDF5 failed to close an object (a file whose last writes failed, e.g. on a full
/// disk). HDF5's exit handler then closes that file again and crashes in H5F__close_cb, so a
/// program ends with std::_Exit instead (exitStatus).
bool closeFailed();
/// Returns `status`; when closeFailed(), flushes the standard streams and ends the process with
/// std::_Exit(status) (skipping the exit handlers) instead of returning.
int exitStatus(int status);

namespace detail {
/// Owns one HDF5 identifier and closes it with the matching H5?close function.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer)
      : _id(id)
      , _closer(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept
      : _id(other._id)
      , _closer(other._closer) {
    other._id = -1;
  }
  Handle& operator=(Handle&& other) noexcept;
  ~Handle() { reset(); }
  hid_t get() const { return _id; }
  bool valid() const { return _id >= 0; }
  void reset();
  /// Gives up ownership without closing; returns the identifier.
  hid_t release() {
    const hid_t id = _id;
    _id = -1;
    return id;
  }

private:
  hid_t _id = -1;
  Closer _closer = nullptr;
};
} // namespace detail

/// Anything that carries attributes: a file (its root group), a group or a dataset.
class Object {
public:
  hid_t id() const { return _handle.get(); }
  const std::string& fileName() const { return _file; }
  /// Path of the object inside the file, "/" for the root.
  const std::string& objectPath() const { return _path; }

  bool hasAttribute(const std::string& name) const;
  std::vector<std::string> attributeNames() const;
  /// Scalar attributes; an existing attribute of the same name is replaced.
  void writeAttribute(const std::string& name, const std::string& value);
  void writeAttribute(const std::string& name, const char* value);
  void writeAttribute(const std::string& name, std::int64_t value);
  void writeAttribute(const std::string& name, double value);
  /// Any other integer type (int, bool, ...) is written as int64.
  template <class Integer, std::enable_if_t<std::is_integral_v<Integer>, int> = 0>
  void writeAttribute(const std::string& name, Integer value) {
    writeAttribute(name, static_cast<std::int64_t>(value));
  }
  /// T = std::string, std::int64_t or double; numeric attributes convert between each other.
  template <class T>
  T readAttribute(const std::string& name) const;
  /// Copies every attribute of `source` (any type and shape) onto this object, replacing those
  /// of the same name.
  void copyAttributesFrom(const Object& source);

protected:
  Object(detail::Handle handle, std::string file, std::string path)
      : _handle(std::move(handle))
      , _file(std::move(file))
      , _path(std::move(path)) {}
  /// "'<path>' in <file>", for messages.
  std::string where() const;
  std::string where(const std::string& child) const;
  std::string childPath(const std::string& child) const;

  detail::Handle _handle;
  std::string _file;
  std::string _path;
};

/// A dataset of any shape; read whole or by its first rows.
class Dataset : public Object {
public:
  /// Extent of each dimension.
  std::vector<hsize_t> shape() const;
  /// Number of rows (extent of the first dimension; 1 for a scalar dataset).
  hsize_t rows() const;
  /// The whole dataset, flattened in row-major order, converted to T.
  template <class T>
  std::vector<T> read() const;
  /// The first `count` rows of a 1-D dataset (count <= rows()).
  template <class T>
  std::vector<T> readRows(hsize_t count) const;
  /// A scalar (or one-element) string dataset.
  std::string readString() const;
  /// The `unit` attribute, or "" when it is absent.
  std::string unit() const;
  /// Writes `count` values over the whole dataset in place (count must equal its size), so a
  /// checkpoint rewritten with the same shapes does not grow the file.
  template <class T>
  void overwrite(const T* values, std::size_t count);
  /// Bytes its data take in the file (after compression; H5Dget_storage_size).
  std::uint64_t storedBytes() const;
  /// Rows per chunk of a chunked 1-D dataset; 0 for any other layout.
  hsize_t chunkRows() const;
  /// The deflate level of a dataset compressed with deflate, 0 for one without.
  int deflateLevel() const;
  /// Whether the byte-shuffle filter runs before its compression.
  bool shuffled() const;

protected:
  friend class Group;
  using Object::Object;
};

/// An extendible chunked 1-D dataset (a column of docs/format.md): created empty, grown by append.
template <class T>
class Column : public Dataset {
public:
  void append(const T* values, std::size_t count);
  void append(const std::vector<T>& values) { append(values.data(), values.size()); }
  void append(T value) { append(&value, 1); }
  /// Shrinks (or grows, filling with zeros) the column to n rows (H5Dset_extent).
  void truncate(hsize_t n);
  hsize_t size() const { return rows(); }

private:
  friend class Group;
  using Dataset::Dataset;
};

class Group : public Object {
public:
  /// Whether a link exists at the relative path (any depth; intermediate groups may be absent).
  bool exists(const std::string& path) const;
  bool isGroup(const std::string& path) const;
  bool isDataset(const std::string& path) const;
  /// Names of the direct members (groups and datasets), in name order.
  std::vector<std::string> members() const;

  /// Creates a group (and missing intermediate groups).
  Group createGroup(const std::string& path);
  Group openGroup(const std::string& path) const;
  /// Opens the group when it exists, creates it otherwise.
  Group requireGroup(const std::string& path);
  /// Unlinks a member (its space is not reclaimed by HDF5).
  void remove(const std::string& path);
  /// Copies the member `path` of `source` (a group with everything below it, or a dataset, with
  /// their attributes; H5Ocopy) to the same path here; its parent groups must exist here.
  void copyMember(const Group& source, const std::string& path);
  /// Writes every `stride`-th row (0, stride, 2 stride, ...) of the 1-D dataset `source` as a new
  /// fixed 1-D dataset `name`, of the source's element type and with its attributes;
  /// deflate_level 1..9 byte-shuffles and deflates it (where the library has zlib), 0 does not.
  Dataset writeEveryNth(const Dataset& source, const std::string& name, hsize_t stride,
                        int deflate_level = 0);

  Dataset openDataset(const std::string& path) const;
  /// Fixed 1-D dataset with `unit` and `description` attributes.
  template <class T>
  Dataset writeDataset(const std::string& name, const std::vector<T>& values,
                       const std::string& unit, const std::string& description);
  /// Fixed 2-D dataset (rows x cols, row-major) with `unit` and `description` attributes.
  template <class T>
  Dataset writeDataset2D(const std::string& name, const T* values, hsize_t rows, hsize_t cols,
                         const std::string& unit, const std::string& description);
  /// Scalar variable-length UTF-8 string dataset (e.g. /config/toml).
  Dataset writeStringDataset(const std::string& name, const std::string& text,
                             const std::string& description);

  /// Empty extendible column with `unit` and `description`; chunk_rows rows per chunk. With
  /// deflate_level in 1..9 each chunk is byte-shuffled (the bytes of equal significance of the
  /// values put together) and deflated (zlib) at that level; 0 stores chunks as they are, and
  /// so does an HDF5 built without zlib (the file is then larger, not different to read).
  template <class T>
  Column<T> createColumn(const std::string& name, const std::string& unit,
                         const std::string& description, hsize_t chunk_rows = 4096,
                         int deflate_level = 0);
  /// An existing 1-D extendible column of element type T.
  template <class T>
  Column<T> openColumn(const std::string& name) const;

protected:
  friend class File;
  using Object::Object;
};

/// Whether this HDF5 library can write deflate-compressed chunks.
bool deflateAvailable();
/// The most bytes a chunk of `bytes` bytes can take in the file: itself uncompressed; deflated,
/// 1.001 bytes + 13, above zlib's compressBound (bytes + bytes/4096 + bytes/16384 + 13), which
/// bounds what HDF5's deflate filter writes (data that does not compress comes out slightly
/// larger than it went in).
std::uint64_t storedChunkBound(std::uint64_t bytes, int deflate_level);

/// An open HDF5 file; as a Group it is the root group "/", and root attributes are its own.
class File : public Group {
public:
  /// Creates a file (no SWMR status flags). HDF5 never reuses the space it frees in it (see
  /// Hdf5.cpp: a killed writer must not leave a compressed chunk over another's old place), so
  /// the file needs HDF5 1.10 or newer to read.
  /// overwrite = false fails when the file exists.
  static File create(const std::string& file_name, bool overwrite = true);
  static File open(const std::string& file_name, Access access);
  /// True when the file exists and has an HDF5 signature.
  static bool isHdf5(const std::string& file_name);
  /// Writes buffered data of the whole file to disk.
  void flush();
  /// Closes the file now, throwing when HDF5 cannot write what it still holds; afterwards the
  /// object is closed whatever the outcome (its destructor does nothing).
  void close();
  bool isOpen() const { return _handle.valid(); }
  /// Makes sure the next `bytes` (plus a margin for HDF5's metadata) can be written: allocates
  /// the disk blocks beyond the file's allocated end now (posix_fallocate), so that a full disk
  /// or a file-size limit fails here, before HDF5 has written anything, and not halfway through
  /// a flush, which leaves metadata that points past the end of the file. Throws gavel::Error
  /// naming the system's reason ("No space left on device", "File too large").
  void reserve(std::uint64_t bytes);
  /// Cuts the blocks reserve() allocated beyond the file's end (after a flush; the file stays
  /// open).
  void trimReserve();
  /// The name messages use, after the file was renamed on disk.
  void setFileName(std::string name) { _file = std::move(name); }

private:
  using Group::Group;
};

} // namespace gavel::hdf5
