#pragma once
/// \file Inspect.hpp
/// `gavel info` and `gavel export`: read run files, never write them.
#include <cstdint>
#include <string>
#include <vector>

namespace gavel::app {

/// Prints what a run file holds; throws gavel::Error for a missing, foreign or corrupt file.
void printRunInfo(const std::string& path);

/// Writes one state of a run file: `format` "lammps-data" (a LAMMPS data file, atom_style
/// sphere, 2D, with an input deck beside it, lammpsDeckPath), "xyz" (extended XYZ, OVITO),
/// "lammps-dump" (a LAMMPS text dump, one frame) or "vtu" (VTK XML unstructured grid,
/// ParaView: disks as points, contacts as lines with their forces). `from`: "checkpoint" (the
/// latest state), "sample" (after preparation) or "snapshot:K". Every format numbers the disks
/// gavel global ID + 1 and lists them in ID order. The contacts (vtu lines, the per-disk
/// contact counts) are the state's stored ones (a snapshot's list, the checkpoint's neighbour
/// rows), or for /sample, which stores none, every pair whose disks overlap. Refuses an output
/// that is the input, an existing output unless overwrite, and a state with non-finite values.
void exportRun(const std::string& path, const std::string& format, const std::string& from,
               const std::string& out, bool overwrite);

/// One output of exportSnapshots.
struct SnapshotExport {
  std::string format; ///< "xyz", "lammps-dump" or "vtu"
  std::string out;    ///< the file; for vtu the collection (.pvd)
};

/// `gavel export --all-snapshots`: every /snapshots/<k> of a run file in order of k, as one
/// multi-frame extended XYZ file, one multi-frame LAMMPS dump, or a ParaView collection (.pvd)
/// whose frames are snapshotFramePath(out, k), each at its eps_y. Every output is checked
/// (not the input, not existing unless overwrite) before any is written. Returns the files
/// written.
std::vector<std::string> exportSnapshots(const std::string& path,
                                         const std::vector<SnapshotExport>& outputs,
                                         bool overwrite);

/// The VTU file of snapshot k beside a collection: `x.pvd` -> `x-000k.vtu` (at least 4 digits).
std::string snapshotFramePath(const std::string& pvd, std::size_t k);

/// `gavel export --format catalog`: a reduced run file that `gavel analyze` and `gavel plot`
/// read like the run itself: the root attributes, /config, /sample and /catalog copied whole,
/// and /timeseries thinned to at most `timeseries_rows` rows (every k-th row, k stored as the
/// root attribute reduced_timeseries_stride); no checkpoint, traces or snapshots. Written to
/// `out`.partial and renamed when complete. Refuses an existing `out` unless overwrite.
void exportReducedRun(const std::string& path, const std::string& out, std::int64_t timeseries_rows,
                      bool overwrite);

/// The LAMMPS input deck beside a data file: `x.data` -> `x.in`, any other name + ".in".
std::string lammpsDeckPath(const std::string& data_file);

} // namespace gavel::app
