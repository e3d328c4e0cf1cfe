#pragma once
/// \file RunReader.hpp
/// Read access to a gavel run file (docs/format.md): root and /sample attributes, the
/// column groups /timeseries and /catalog (read to their common, i.e. minimum, length, since a
/// run that stopped early may leave columns of unequal length), the /traces/<k> groups and
/// /config/toml. Columns are read on demand and converted to double.
#include "core/FileLock.hpp"
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gavel::analysis {

class RunReader {
public:
  /// The format this reader knows (docs/format.md, core/RunFileSchema.hpp); newer files are
  /// read with a warning.
  static constexpr std::int64_t supported_format_version = format::kRunFormatVersion;

  /// Opens read-only under a shared lock; throws gavel::Error when the file is missing, is not
  /// HDF5, has no root attribute format = "gavel-run" (format::kRunFormat), or is being written
  /// by a run.
  explicit RunReader(const std::string& path);

  const std::string& path() const { return _path; }
  /// File name without directories and extension.
  std::string stem() const;
  /// Root attribute `preset`, or "".
  std::string preset() const;
  /// Root attribute `format_version`, or 0 when absent.
  std::int64_t formatVersion() const;

  /// A numeric attribute of the root group or of `/sample` (the root one wins).
  std::optional<double> numberAttribute(const std::string& name) const;
  /// A numeric attribute of `group` ("/" for the root).
  std::optional<double> numberAttribute(const std::string& group, const std::string& name) const;
  std::optional<std::string> stringAttribute(const std::string& name) const;

  bool hasGroup(const std::string& group) const;
  /// 1-D datasets of the group, in name order.
  std::vector<std::string> columnNames(const std::string& group) const;
  bool hasColumn(const std::string& group, const std::string& name) const;
  /// Common length of the group's 1-D datasets (0 for an absent or empty group).
  std::size_t rows(const std::string& group) const;
  /// The longest column of the group (for the unequal-length warning).
  std::size_t longestColumn(const std::string& group) const;
  /// The first rows(group) entries of the column; throws gavel::Error when it is absent.
  std::vector<double> column(const std::string& group, const std::string& name) const;
  /// hasColumn and column for a column of the run-file schema (core/RunFileSchema.hpp).
  bool hasColumn(const format::Table& table, const format::Column& c) const {
    return hasColumn(std::string(table.group), std::string(c.name));
  }
  std::vector<double> column(const format::Table& table, const format::Column& c) const {
    return column(std::string(table.group), std::string(c.name));
  }
  /// The column's `unit` attribute ("" when absent).
  std::string unit(const std::string& group, const std::string& name) const;

  /// Names of the groups under /traces (the avalanche indices as written), in name order.
  std::vector<std::string> traces() const;
  /// /config/toml, or "" when absent.
  std::string configToml() const;

private:
  void measure(const std::string& group) const;

  std::string _path;
  FileLock _lock; ///< shared: a file a run is writing is refused
  hdf5::File _file;
  mutable std::map<std::string, std::pair<std::size_t, std::size_t>> _lengths; ///< min, max
};

} // namespace gavel::analysis
