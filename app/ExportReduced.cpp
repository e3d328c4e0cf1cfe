/// \file ExportReduced.cpp
/// `gavel export --format catalog`: the reduced run file (root attributes, /config, /sample,
/// /catalog, every k-th /timeseries row) that `gavel analyze` and `gavel plot` read like the run.
#include "app/Inspect.hpp"
#include "app/RunFileAccess.hpp"
#include <filesystem>

namespace gavel::app {

using detail::checkExportTarget;
using detail::openRun;

void exportReducedRun(const std::string& path, const std::string& out, std::int64_t timeseries_rows,
                      bool overwrite) {
  if (timeseries_rows < 2)
    throw Error("gavel export: --timeseries-rows = " + std::to_string(timeseries_rows) +
                " is too small (expected at least 2)");
  checkExportTarget(path, out, overwrite);
  FileLock lock;
  const auto f = openRun(path, "gavel export", lock);
  std::filesystem::path const source = std::filesystem::weakly_canonical(path);
  std::filesystem::path const target = std::filesystem::weakly_canonical(out);
  if (source == target)
    throw Error("gavel export: --out " + out + " is the run file itself (give another name)");
  // written under a temporary name and renamed at the end: a cut-off export leaves no file
  // that reads as a complete reduced run
  const std::string partial = out + ".partial";
  {
    auto o = hdf5::File::create(partial, true);
    o.copyAttributesFrom(f);
    for (const char* group : {"config", "sample"})
      if (f.exists(group)) o.copyMember(f, group);
    // the columns of /catalog and /timeseries as fixed datasets of exactly their rows (the run
    // file's are extendible, in chunks of thousands of rows); /timeseries every stride-th row.
    // Deflated at level 6 (byte-shuffled): a reduced file is written once and committed, and
    // level 6 takes a D2kSc5 reduced file (14024 catalog rows) from 4.7 to 3.0 MB
    const auto columns = [&](const char* group, std::int64_t stride) {
      const auto from = f.openGroup(group);
      auto to = o.createGroup(group);
      to.copyAttributesFrom(from);
      for (auto const& name : from.members())
        if (from.isDataset(name) && from.openDataset(name).shape().size() == 1)
          to.writeEveryNth(from.openDataset(name), name, static_cast<hsize_t>(stride), 6);
    };
    if (f.isGroup("catalog")) columns("catalog", 1);
    std::int64_t stride = 0;
    if (f.isGroup("timeseries")) {
      const auto from = f.openGroup("timeseries");
      std::int64_t longest = 0;
      for (const auto& name : from.members())
        if (from.isDataset(name))
          longest = std::max<std::int64_t>(longest, from.openDataset(name).rows());
      stride = std::max<std::int64_t>(1, (longest + timeseries_rows - 1) / timeseries_rows);
      columns("timeseries", stride);
    }
    o.writeAttribute("reduced_from", source.filename().string());
    o.writeAttribute("reduced_timeseries_stride", stride);
    o.writeAttribute(
        "reduced_content",
        "root attributes, /config, /sample and /catalog as in the run file (columns as "
        "fixed datasets, deflated); every reduced_timeseries_stride-th row of /timeseries; no "
        "checkpoint, traces or snapshots");
    o.flush();
  }
  std::filesystem::rename(partial, out);
}

} // namespace gavel::app
