#include "analysis/RunReader.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>

namespace gavel::analysis {

namespace {
/// A shared lock on an existing file (a missing one is reported by the HDF5 open that follows).
FileLock sharedLock(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return FileLock();
  return FileLock::acquire(path, FileLock::Mode::Shared, "gavel");
}
} // namespace

RunReader::RunReader(const std::string& path)
    : _path(path)
    , _lock(sharedLock(path))
    , _file(hdf5::File::open(path, hdf5::Access::ReadOnly)) {
  const std::string expected(format::kRunFormat);
  if (!_file.hasAttribute("format")) {
    throw Error(path +
                ": not a gavel run file (the root attribute 'format' is missing; "
                "expected \"" +
                expected + "\", docs/format.md)");
  }
  std::string found;
  try {
    found = _file.readAttribute<std::string>("format");
  } catch (const Error&) {
    throw Error(path + ": not a gavel run file (the root attribute 'format' is not a string)");
  }
  if (found != expected) {
    throw Error(path + ": not a gavel run file (root attribute format = \"" + found +
                "\", expected \"" + expected + "\")");
  }
}

std::string RunReader::stem() const {
  return std::filesystem::path(_path).stem().string();
}

std::string RunReader::preset() const {
  return stringAttribute("preset").value_or("");
}

std::int64_t RunReader::formatVersion() const {
  if (!_file.hasAttribute("format_version")) return 0;
  return _file.readAttribute<std::int64_t>("format_version");
}

std::optional<double> RunReader::numberAttribute(const std::string& group,
                                                 const std::string& name) const {
  if (group != "/" && !_file.isGroup(group)) return std::nullopt;
  const hdf5::Group location = group == "/" ? _file.openGroup("/") : _file.openGroup(group);
  if (!location.hasAttribute(name)) return std::nullopt;
  try {
    return location.readAttribute<double>(name);
  } catch (const Error&) {
    return std::nullopt; // present but not a number: treated as absent
  }
}

std::optional<double> RunReader::numberAttribute(const std::string& name) const {
  if (auto root = numberAttribute("/", name)) return root;
  return numberAttribute("sample", name);
}

std::optional<std::string> RunReader::stringAttribute(const std::string& name) const {
  if (!_file.hasAttribute(name)) return std::nullopt;
  try {
    return _file.readAttribute<std::string>(name);
  } catch (const Error&) {
    return std::nullopt;
  }
}

bool RunReader::hasGroup(const std::string& group) const {
  return _file.isGroup(group);
}

std::vector<std::string> RunReader::columnNames(const std::string& group) const {
  std::vector<std::string> names;
  if (!hasGroup(group)) return names;
  const hdf5::Group location = _file.openGroup(group);
  for (const std::string& member : location.members()) {
    if (!location.isDataset(member)) continue;
    if (location.openDataset(member).shape().size() == 1) names.push_back(member);
  }
  return names;
}

bool RunReader::hasColumn(const std::string& group, const std::string& name) const {
  return hasGroup(group) && _file.isDataset(group + "/" + name);
}

void RunReader::measure(const std::string& group) const {
  if (_lengths.count(group) > 0) return;
  std::size_t shortest = std::numeric_limits<std::size_t>::max(), longest = 0;
  for (const std::string& name : columnNames(group)) {
    const auto rows = static_cast<std::size_t>(_file.openDataset(group + "/" + name).rows());
    shortest = std::min(shortest, rows);
    longest = std::max(longest, rows);
  }
  if (longest == 0) shortest = 0;
  _lengths[group] = {shortest, longest};
}

std::size_t RunReader::rows(const std::string& group) const {
  measure(group);
  return _lengths[group].first;
}

std::size_t RunReader::longestColumn(const std::string& group) const {
  measure(group);
  return _lengths[group].second;
}

std::vector<double> RunReader::column(const std::string& group, const std::string& name) const {
  if (!hasColumn(group, name)) {
    throw Error(_path + ": column '/" + group + "/" + name + "' is missing");
  }
  const hdf5::Dataset dataset = _file.openDataset(group + "/" + name);
  if (dataset.shape().size() != 1) {
    throw Error(_path + ": '/" + group + "/" + name + "' is not a 1-D column");
  }
  return dataset.readRows<double>(rows(group));
}

std::string RunReader::unit(const std::string& group, const std::string& name) const {
  if (!hasColumn(group, name)) return "";
  return _file.openDataset(group + "/" + name).unit();
}

std::vector<std::string> RunReader::traces() const {
  std::vector<std::string> names;
  if (!hasGroup("traces")) return names;
  const hdf5::Group traces = _file.openGroup("traces");
  for (const std::string& member : traces.members()) {
    if (traces.isGroup(member)) names.push_back(member);
  }
  return names;
}

std::string RunReader::configToml() const {
  if (!_file.isDataset("config/toml")) return "";
  return _file.openDataset("config/toml").readString();
}

} // namespace gavel::analysis
