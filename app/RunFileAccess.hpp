#pragma once
/// \file RunFileAccess.hpp
/// What `gavel info` and `gavel export` share: a run file opened for reading under the readers'
/// lock, attributes as text, the rows of a schema table, and the check of an export's target.
#include "core/Error.hpp"
#include "core/FileLock.hpp"
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>

namespace gavel::app::detail {

/// The run file, read under a shared lock (held in `lock`): a file a run is writing is refused.
inline hdf5::File openRun(const std::string& path, const std::string& who, FileLock& lock) {
  if (!hdf5::File::isHdf5(path))
    throw Error("gavel: " + path + " is not an HDF5 file (or does not exist)");
  lock = FileLock::acquire(path, FileLock::Mode::Shared, who);
  auto f = hdf5::File::open(path, hdf5::Access::ReadOnly);
  const std::string expected(format::kRunFormat);
  if (!f.hasAttribute("format") || f.readAttribute<std::string>("format") != expected)
    throw Error("gavel: " + path +
                " is an HDF5 file but not a gavel run file (no root attribute format = \"" +
                expected + "\")");
  return f;
}

template <class T>
std::string attr(const hdf5::Object& o, const std::string& name) {
  if (!o.hasAttribute(name)) return "-";
  std::ostringstream s;
  s << std::setprecision(6) << o.readAttribute<T>(name);
  return s.str();
}

/// The rows of a table of the run-file schema, as its column `column` holds them (0 when absent).
inline std::int64_t rows(const hdf5::File& f, const format::Table& table, std::string_view column) {
  const std::string p = std::string(table.group) + "/" + std::string(table.column(column).name);
  return f.isDataset(p) ? static_cast<std::int64_t>(f.openDataset(p).rows()) : 0;
}

/// An output that is not one of the inputs, and replaces an existing file only when asked to.
inline void checkExportTarget(const std::string& input, const std::string& out, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(out, error))
    throw Error("gavel export: --out " + out + " is a folder; give a file name");
  if (fs::exists(out, error)) {
    if (fs::equivalent(input, out, error))
      throw Error("gavel export: the output " + out +
                  " is the run file being exported; give "
                  "another --out");
    if (!overwrite) throw Error("gavel export: " + out + " exists; pass --overwrite to replace it");
  }
}

} // namespace gavel::app::detail
