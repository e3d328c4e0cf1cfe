#pragma once
/// \file Inspect.hpp
/// `gavel info` and `gavel export`: read run files, never write them.
#include <cstdint>
#include <string>

namespace gavel {
namespace host {

/// Prints what a run file holds; throws gavel::Error for a missing, foreign or corrupt file.
void printRunInfo(std::string const& path);

/// Writes the packing of a run file as a LAMMPS data file (atom_style sphere, 2D) with an input
/// deck beside it (lammpsDeckPath), or as an extended XYZ file (OVITO). `from`: "checkpoint"
/// (the latest state), "sample" (after preparation) or "snapshot:K". Every format numbers the
/// disks gavel global ID + 1 and lists them in ID order. Refuses an output that is the input,
/// an existing output unless overwrite, and a state with non-finite values.
void exportRun(std::string const& path, std::string const& format, std::string const& from,
               std::string const& out, bool overwrite);

/// `gavel export --format catalog`: a reduced run file that `gavel analyze` and `gavel plot`
/// read like the run itself: the root attributes, /config, /sample and /catalog copied whole,
/// and /timeseries thinned to at most `timeseries_rows` rows (every k-th row, k stored as the
/// root attribute reduced_timeseries_stride); no checkpoint, traces or snapshots. Written to
/// `out`.partial and renamed when complete. Refuses an existing `out` unless overwrite.
void exportReducedRun(std::string const& path, std::string const& out, std::int64_t timeseries_rows,
                      bool overwrite);

/// The LAMMPS input deck beside a data file: `x.data` -> `x.in`, any other name + ".in".
std::string lammpsDeckPath(std::string const& data_file);

} // namespace host
} // namespace gavel
