#include "host/run/RunFile.hpp"
#include "core/DurableCopy.hpp"
#include "host/run/Blob.hpp"
#include "host/run/RowColumns.hpp"
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace gavel::host {

namespace {

using detail::appendRows;
using detail::kCatalogChunkRows;
using detail::kCatalogColumns;
using detail::kDeflateLevel;
using detail::kTimeseriesChunkRows;
using detail::kTimeseriesColumns;
using detail::kTraceChunkRows;
using detail::kTraceColumns;
using detail::makeColumns;
using detail::put;
using detail::putBlob;
using detail::truncateRows;

/// Wall positions [m] as attributes wall_left, wall_right, wall_bottom, wall_top (`gavel export`
/// puts its walls there).
void writeWalls(hdf5::Group& g, const double* wall_position) {
  g.writeAttribute("wall_left", wall_position[0]);
  g.writeAttribute("wall_right", wall_position[1]);
  g.writeAttribute("wall_bottom", wall_position[2]);
  g.writeAttribute("wall_top", wall_position[3]);
}

void checkFormat(const hdf5::File& f, const std::string& path) {
  if (!f.hasAttribute("format") || f.readAttribute<std::string>("format") != format::kRunFormat)
    throw Error("gavel: " + path +
                " is an HDF5 file but not a gavel run file (no root attribute "
                "format = \"gavel-run\")");
  const auto version = f.readAttribute<std::int64_t>("format_version");
  if (version > format::kRunFormatVersion)
    throw Error("gavel: " + path + " has run-file format version " + std::to_string(version) +
                "; this gavel reads versions up to " + std::to_string(format::kRunFormatVersion));
}

} // namespace

RunFile RunFile::create(const std::string& path, bool overwrite, const RunIdentity& id,
                        const std::string& config_toml) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(path, error))
    throw Error("gavel run: --out " + path + " is a folder; give the run file's name, e.g. " +
                (fs::path(path) / "run.h5").string());
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, error))
    throw Error("gavel run: cannot write " + path + ": the folder " + parent.string() +
                " does not exist");
  FileLock replaced;
  if (fs::exists(path, error)) {
    if (!overwrite)
      throw Error("gavel run: " + path + " exists; pass --overwrite to replace it, or --resume " +
                  path + " to continue it");
    if (!fs::is_regular_file(path, error))
      throw Error("gavel run: " + path + " exists and is not a regular file; it is not replaced");
    // held until the new run has its first checkpoint and takes the name
    replaced = FileLock::acquire(path, FileLock::Mode::Exclusive, "gavel run --overwrite");
  }
  const std::string partial = path + ".partial";
  // locked before HDF5 truncates it: a run preparing the same file is refused, a stale one
  // (left by a killed run, which never holds a checkpoint) is replaced
  FileLock lock = FileLock::acquire(partial, FileLock::Mode::Exclusive, "gavel run", true);
  RunFile rf(hdf5::File::create(partial, true), path, std::move(lock));
  rf._partial = partial;
  rf._replaced_lock = std::move(replaced);
  auto& f = rf._file;
  f.writeAttribute("format", std::string(format::kRunFormat));
  f.writeAttribute("format_version", format::kRunFormatVersion);
  f.writeAttribute("gavel_version", id.gavel_version);
  f.writeAttribute("git_commit", id.git_commit);
  f.writeAttribute("created", id.created);
  f.writeAttribute("backend", id.backend);
  f.writeAttribute("preset", id.preset);
  f.writeAttribute("seed", id.seed);
  f.createGroup("config").writeStringDataset("toml", config_toml,
                                             "the full resolved configuration (TOML)");
  rf.createColumns();
  f.flush();
  return rf;
}

RunFile::RunFile(RunFile&& other) noexcept
    : _file(std::move(other._file))
    , _path(std::move(other._path))
    , _timeseries(std::move(other._timeseries))
    , _catalog(std::move(other._catalog))
    , _trace(std::move(other._trace))
    , _open_trace(other._open_trace)
    , _lock(std::move(other._lock))
    , _replaced_lock(std::move(other._replaced_lock))
    , _partial(std::move(other._partial))
    , _physics(std::move(other._physics))
    , _current(std::move(other._current))
    , _checkpoint_step(other._checkpoint_step)
    , _failed(other._failed)
    , _restored(other._restored) {
  other._partial.clear();
}

RunFile::~RunFile() {
  if (_partial.empty()) {
    // the space reserve() allocated beyond the end goes, unless a write failed (then nothing
    // more is written to the file)
    if (!_failed && _file.isOpen()) {
      try {
        _file.flush();
        _file.trimReserve();
        // closed cleanly: the file is whole on disk, and its backup is no longer needed (nor
        // the part of one that a kill during a copy left)
        _file.close();
        std::error_code error;
        std::filesystem::remove(backupPath(_path), error);
        std::filesystem::remove(backupPath(_path) + ".partial", error);
      } catch (const Error&) {
      }
    }
    return;
  }
  // a run that ends before its first checkpoint leaves nothing to resume: its file goes
  try {
    _file.close();
  } catch (const Error&) {
  }
  std::error_code error;
  std::filesystem::remove(_partial, error);
}

void RunFile::promote() {
  if (_partial.empty()) return;
  std::error_code error;
  // a backup left beside the name by an earlier run that was killed is that run's, not this one's
  std::filesystem::remove(backupPath(_path), error);
  if (error)
    throw Error("gavel run: cannot remove " + backupPath(_path) + ", the backup of the run that " +
                _path + " held (" + error.message() + ")");
  std::filesystem::rename(_partial, _path, error);
  if (error)
    throw Error("gavel run: cannot rename " + _partial + " to " + _path + " (" + error.message() +
                ")");
  _partial.clear();
  _replaced_lock.release();
  _file.setFileName(_path);
}

void RunFile::createColumns() {
  auto ts = _file.createGroup("timeseries");
  makeColumns(ts, kTimeseriesColumns, kTimeseriesChunkRows);
  ts.writeAttribute("rows", std::int64_t(0));
  auto cat = _file.createGroup("catalog");
  makeColumns(cat, kCatalogColumns, kCatalogChunkRows);
  cat.writeAttribute("rows", std::int64_t(0));
  _file.createGroup("traces");
  _file.createGroup("snapshots");
}

RunFile RunFile::openForResume(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error) && std::filesystem::exists(path + ".partial", error))
    throw Error("gavel run --resume: " + path + " does not exist; " + path +
                ".partial is a run that " +
                (FileLock::heldElsewhere(path + ".partial", FileLock::Mode::Exclusive)
                     ? "is being prepared now"
                     : "was stopped before its first checkpoint (nothing to resume); start it "
                       "again with gavel run"));
  const std::string backup = backupPath(path);
  if (!std::filesystem::exists(path, error))
    throw Error("gavel run --resume: " + path + " does not exist" +
                (std::filesystem::exists(backup, error)
                     ? "; " + backup + " is a copy of it at a checkpoint (copy it to " + path +
                           " to resume from there)"
                     : std::string()));
  // a backup beside the file: the process that wrote it did not close it (killed, or it ended
  // with an error), and the backup is the file as it was at its last checkpoint, whole. It is
  // restored once the file is locked (a run still writing it refuses the lock).
  const bool restore = std::filesystem::is_regular_file(backup, error);
  if (!restore && !hdf5::File::isHdf5(path))
    throw Error("gavel run --resume: " + path + " is not an HDF5 file");
  FileLock lock = FileLock::acquire(path, FileLock::Mode::Exclusive, "gavel run --resume");
  if (restore) {
    restoreFileDurably(backup, path);
    if (!hdf5::File::isHdf5(path))
      throw Error("gavel run --resume: " + path + " (restored from " + backup +
                  ") is not an HDF5 file");
  }
  RunFile rf(hdf5::File::open(path, hdf5::Access::ReadWrite), path, std::move(lock));
  rf._restored = restore;
  checkFormat(rf._file, path);
  if (!rf.hasCheckpoint())
    throw Error("gavel run --resume: " + path +
                " holds no checkpoint (the run was stopped before it wrote its first one); "
                "start it again with gavel run --overwrite");
  return rf;
}

std::string RunFile::configToml() const {
  return _file.openDataset("config/toml").readString();
}

void RunFile::writeSample(const SampleRecord& s) {
  _file.reserve(static_cast<std::uint64_t>(s.radius.size() * 3 * 8 +
                                           (s.calibration_friction.size() * 2 + 64) * 8));
  auto g = _file.requireGroup("sample");
  put(g, "radius", s.radius, "m", "disk radii by global ID after preparation");
  if (g.isDataset("position0")) g.remove("position0");
  g.writeDataset2D("position0", s.position.data(), s.position.size() / 2, 2, "m",
                   "disk centres by global ID after preparation (box centre at the origin)");
  g.writeAttribute("N", s.particles);
  g.writeAttribute("porosity0", s.porosity0);
  g.writeAttribute("friction_compaction", s.friction_compaction);
  g.writeAttribute("width0", s.width0);
  g.writeAttribute("height0", s.height0);
  g.writeAttribute("mean_mass", s.mean_mass);
  g.writeAttribute("confining_stress", s.confining_stress);
  g.writeAttribute("strain_rate", s.strain_rate);
  g.writeAttribute("rate_parameter_S", s.rate_parameter);
  g.writeAttribute("timestep", s.timestep);
  g.writeAttribute("coordination0", s.coordination0);
  g.writeAttribute("coordination_mechanical0", s.coordination_mechanical0);
  g.writeAttribute("anisotropy0", s.anisotropy0);
  g.writeAttribute("rigidity_ratio0", s.rigidity_ratio0);
  g.writeAttribute("preparation_steps", s.preparation_steps);
  g.writeAttribute("preparation_velocity_resets", s.velocity_resets);
  writeWalls(g, s.wall_position);
  g.writeAttribute("porosity_target", s.porosity_target);
  g.writeAttribute("porosity_tolerance", s.porosity_tolerance);
  g.writeAttribute("porosity_target_missed", std::int64_t(s.porosity_warning.empty() ? 0 : 1));
  if (!s.porosity_warning.empty()) g.writeAttribute("warning", s.porosity_warning);
  if (!s.calibration_friction.empty()) {
    put(g, "calibration_friction", s.calibration_friction, "1",
        "compaction friction of each calibration trial");
    put(g, "calibration_porosity", s.calibration_porosity, "1",
        "porosity reached by each calibration trial");
  }
  _file.writeAttribute("confining_stress", s.confining_stress);
  _file.flush();
}

void RunFile::beginTrace(std::int64_t avalanche, const std::vector<TraceRow>& before) {
  endTrace();
  auto g = _file.requireGroup("traces").createGroup(std::to_string(avalanche));
  makeColumns(g, kTraceColumns, kTraceChunkRows);
  g.writeAttribute("rows", std::int64_t(0));
  g.writeAttribute("avalanche", avalanche);
  _open_trace = avalanche;
  _trace = before;
}

void RunFile::flushTrace() {
  if (_open_trace < 0 || _trace.empty()) return;
  auto g = _file.openGroup("traces/" + std::to_string(_open_trace));
  appendRows(g, _trace, kTraceColumns);
  g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("step").rows()));
  _trace.clear();
}

void RunFile::endTrace() {
  flushTrace();
  _open_trace = -1;
}

ContactList touchingPairs(const HostParticles& p, const SystemState& state) {
  ContactList c;
  const std::size_t n = p.size();
  const auto cap = static_cast<std::size_t>(state.capacity);
  for (std::size_t i = 0; i < n; ++i) {
    for (int s = 0; s < state.neighbor_count[i]; ++s) {
      const std::size_t slot = i * cap + static_cast<std::size_t>(s);
      const auto j = static_cast<std::size_t>(state.neighbor_partner[slot]);
      if (p.id[i] >= state.neighbor_partner_id[slot]) continue;
      const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
      const double overlap = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap <= 0) continue;
      c.pairs.push_back(p.id[i]);
      c.pairs.push_back(state.neighbor_partner_id[slot]);
      c.overlap.push_back(overlap);
      c.tangential_force.push_back(state.tangential_force[slot]);
    }
  }
  return c;
}

void RunFile::writeSnapshot(std::int64_t k, double strain_y, double target_strain,
                            std::int64_t step, const HostParticles& p, const SystemState& state) {
  _file.reserve(static_cast<std::uint64_t>(p.size()) * 6 * 8 +
                static_cast<std::uint64_t>(state.tangential_force.size()) * 32);
  auto g = _file.requireGroup("snapshots").createGroup(std::to_string(k));
  const std::size_t n = p.size();
  std::vector<double> pos(2 * n), vel(2 * n), rad(n), omega(n);
  for (std::size_t i = 0; i < n; ++i) { // by global ID
    const std::size_t at = static_cast<std::size_t>(p.id[i]);
    pos[2 * at] = p.x[i];
    pos[2 * at + 1] = p.y[i];
    vel[2 * at] = p.vx[i];
    vel[2 * at + 1] = p.vy[i];
    rad[at] = p.radius[i];
    omega[at] = p.omega[i];
  }
  g.writeDataset2D("position", pos.data(), n, 2, "m", "disk centres by global ID");
  g.writeDataset2D("velocity", vel.data(), n, 2, "m/s", "half-step velocities by global ID");
  g.writeDataset("angular_velocity", omega, "rad/s", "half-step angular velocities by global ID");
  g.writeDataset("radius", rad, "m", "radii by global ID");
  // contact list: pairs (lower ID, higher ID) that touch, with their overlap and tangential force
  const ContactList c = touchingPairs(p, state);
  g.writeDataset2D("contacts", c.pairs.data(), c.pairs.size() / 2, 2, "1",
                   "touching pairs (lower global ID, higher global ID)");
  g.writeDataset("contact_overlap", c.overlap, "m",
                 "overlap delta of each contact (F_n = k_n delta)");
  g.writeDataset("contact_tangential_force", c.tangential_force, "N",
                 "stored tangential force on the lower-ID disk along t = z x n");
  g.writeAttribute("strain_y", strain_y);
  g.writeAttribute("target_strain", target_strain);
  g.writeAttribute("step", step);
  writeWalls(g, state.control.kinematics.wall_position);
  _file.flush();
}

double RunFile::snapshotStrain(std::int64_t k) const {
  const std::string group = "snapshots/" + std::to_string(k);
  if (!_file.isGroup(group) || !_file.openGroup(group).hasAttribute("strain_y"))
    throw Error("gavel run --resume: " + _path + " has no /" + group +
                " with attribute strain_y, which its checkpoint counts (driver snapshots = " +
                std::to_string(k + 1) + ")");
  return _file.openGroup(group).readAttribute<double>("strain_y");
}

namespace {
/// The most bytes that appending `added` rows to `columns` 8-byte columns of `rows` rows, in
/// chunks of `chunk` rows, can allocate: every chunk the rows touch, at its largest size. A
/// compressed chunk is written anew each time rows are added to it (the partly filled last one
/// too), and may not fit where it was.
std::uint64_t chunkBytes(std::uint64_t rows, std::uint64_t added, std::size_t columns,
                         std::uint64_t chunk) {
  if (added == 0) return 0;
  const std::uint64_t chunks = (rows + added + chunk - 1) / chunk - rows / chunk;
  return chunks * hdf5::storedChunkBound(chunk * 8u, kDeflateLevel) * columns;
}
} // namespace

void RunFile::flush() {
  const auto rowsOf = [this](const std::string& column) -> std::uint64_t {
    return _file.isDataset(column) ? _file.openDataset(column).rows() : 0;
  };
  std::uint64_t bytes = chunkBytes(rowsOf("timeseries/step"), _timeseries.size(),
                                   format::kTimeseries.size, kTimeseriesChunkRows) +
                        chunkBytes(rowsOf("catalog/index"), _catalog.size(), format::kCatalog.size,
                                   kCatalogChunkRows);
  if (_open_trace >= 0)
    bytes += chunkBytes(rowsOf("traces/" + std::to_string(_open_trace) + "/step"), _trace.size(),
                        format::kTraces.size, kTraceChunkRows);
  _file.reserve(bytes);
  if (!_timeseries.empty()) {
    auto g = _file.openGroup("timeseries");
    appendRows(g, _timeseries, kTimeseriesColumns);
    g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("step").rows()));
    _timeseries.clear();
  }
  if (!_catalog.empty()) {
    auto g = _file.openGroup("catalog");
    appendRows(g, _catalog, kCatalogColumns);
    g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("index").rows()));
    _catalog.clear();
  }
  flushTrace();
  _file.flush();
}

bool RunFile::hasCheckpoint() const {
  return _file.isGroup("checkpoint") && _file.openGroup("checkpoint").hasAttribute("current");
}

void RunFile::writeCheckpoint(const Checkpoint& c) {
  flush();
  auto root = _file.requireGroup("checkpoint");
  // the slot not holding the checkpoint in use: after a resume from the older slot (the current
  // one being damaged) that is the damaged one
  std::string current = _current;
  if (current.empty() && root.hasAttribute("current"))
    current = root.readAttribute<std::string>("current");
  const std::string spare = current == "slot0" ? "slot1" : "slot0";
  // everything the slot holds, as if each dataset were new
  const std::size_t n = c.system.particles.size();
  const auto slots = n * static_cast<std::size_t>(std::max(c.system.capacity, 0));
  _file.reserve(static_cast<std::uint64_t>(16 * n * 8 + slots * 16 + sizeof(kernels::ControlState) +
                                           sizeof(AvalancheRecorderState) + sizeof(DriverState) +
                                           c.trace_buffer.size() * sizeof(TraceRow)));
  auto g = root.requireGroup(spare);
  g.writeAttribute("complete", std::int64_t(0));
  _file.flush();
  const auto& s = c.system;
  const auto& p = s.particles;
  put(g, "x", p.x, "m", "positions x^n, memory order");
  put(g, "y", p.y, "m", "");
  put(g, "vx", p.vx, "m/s", "velocities v^{n-1/2}");
  put(g, "vy", p.vy, "m/s", "");
  put(g, "omega", p.omega, "rad/s", "angular velocities");
  put(g, "radius", p.radius, "m", "radii");
  put(g, "mass", p.mass, "kg", "masses (density-scaled)");
  put(g, "inertia", p.inertia, "kg m^2", "moments of inertia");
  put(g, "fx", p.fx, "N", "last contact + wall forces");
  put(g, "fy", p.fy, "N", "");
  put(g, "torque", p.torque, "N m", "last contact torques");
  put(g, "id", p.id, "1", "global IDs");
  put(g, "reference_x", s.reference_x, "m", "positions at the last neighbour build");
  put(g, "reference_y", s.reference_y, "m", "");
  put(g, "reference_radius", s.reference_radius, "m", "radii at the last neighbour build");
  put(g, "neighbor_count", s.neighbor_count, "1", "listed partners per particle");
  put(g, "neighbor_partner", s.neighbor_partner, "1", "N x capacity: local partner index");
  put(g, "neighbor_partner_id", s.neighbor_partner_id, "1", "N x capacity: partner global ID");
  put(g, "tangential_force", s.tangential_force, "N", "N x capacity: tangential history");
  putBlob(g, "control", s.control, "controller state (walls, gate, accumulators), raw bytes");
  putBlob(g, "recorder", c.recorder, "avalanche recorder state, raw bytes");
  // the lengths of every group as flushed: a resume truncates back to them
  DriverState driver = c.driver;
  driver.timeseries_rows = static_cast<std::int64_t>(_file.openDataset("timeseries/step").rows());
  driver.catalog_rows = static_cast<std::int64_t>(_file.openDataset("catalog/index").rows());
  driver.open_trace = _open_trace;
  driver.open_trace_rows =
      _open_trace >= 0
          ? static_cast<std::int64_t>(
                _file.openDataset("traces/" + std::to_string(_open_trace) + "/step").rows())
          : 0;
  putBlob(g, "driver", driver, "run driver state, raw bytes");
  std::vector<std::int64_t> trace_words((c.trace_buffer.size() * sizeof(TraceRow) + 7) / 8, 0);
  if (!c.trace_buffer.empty())
    std::memcpy(trace_words.data(), c.trace_buffer.data(),
                c.trace_buffer.size() * sizeof(TraceRow));
  put(g, "trace_buffer", trace_words, "1", "rows kept for a coming trace, raw bytes");
  g.writeAttribute("trace_buffer_rows", static_cast<std::int64_t>(c.trace_buffer.size()));
  g.writeAttribute("trace_row_bytes", static_cast<std::int64_t>(sizeof(TraceRow)));
  g.writeAttribute("capacity", static_cast<std::int64_t>(s.capacity));
  g.writeAttribute("friction", s.friction);
  g.writeAttribute("damping_translational", s.damping.translational);
  g.writeAttribute("damping_rotational", s.damping.rotational);
  g.writeAttribute("mean_diameter", s.mean_diameter);
  g.writeAttribute("rebuilds", s.rebuilds);
  g.writeAttribute("step", s.control.step);
  if (!_physics.empty()) g.writeAttribute("physics_toml", _physics);
  g.writeAttribute("complete", std::int64_t(1));
  _file.flush();
  root.writeAttribute("current", spare);
  root.writeAttribute("step", s.control.step);
  _file.flush();
  _current = spare;
  _checkpoint_step = s.control.step;
  _file.trimReserve();
  // a run that replaces a file does so only once it has taken steps: the checkpoint at the
  // start of loading does not prove that it can (loading.strain_rate = 1e300 fails at step 2)
  if (c.driver.seen_any || !_replaced_lock.held()) promote();
  if (_partial.empty()) writeBackup();
}

void RunFile::writeBackup() {
  // HDF5 writes its metadata in place, in an order that a kill can interrupt anywhere (an
  // object header pointing to a block not yet written, docs/runs.md): a kill during a later
  // write may leave this file unreadable. The copy, made while nothing is being written, is
  // whole; openForResume restores the file from it.
  try {
    copyFileDurably(_path, backupPath(_path));
  } catch (const Error&) {
    // the file itself is whole (just flushed): an older backup must not stand for it
    std::error_code error;
    std::filesystem::remove(backupPath(_path), error);
    throw;
  }
}

Checkpoint RunFile::readCheckpoint(const Config& config, std::vector<std::string>* skipped) {
  Checkpoint c = readValidCheckpoint(_file, _path, config, skipped);
  _current = c.slot;
  _checkpoint_step = c.system.control.step;
  return c;
}

void RunFile::truncateTo(const DriverState& d) {
  _file.reserve(0);
  auto ts = _file.openGroup("timeseries");
  truncateRows(ts, static_cast<hsize_t>(d.timeseries_rows), kTimeseriesColumns);
  auto cat = _file.openGroup("catalog");
  truncateRows(cat, static_cast<hsize_t>(d.catalog_rows), kCatalogColumns);
  // traces: groups of avalanches that began after the checkpoint go; the one open at the
  // checkpoint goes back to its length then
  auto traces = _file.openGroup("traces");
  for (const auto& name : traces.members()) {
    const std::int64_t k = std::stoll(name);
    if (k >= d.catalog_rows && k != d.open_trace) traces.remove(name);
  }
  if (d.open_trace >= 0 && traces.isGroup(std::to_string(d.open_trace))) {
    auto g = traces.openGroup(std::to_string(d.open_trace));
    truncateRows(g, static_cast<hsize_t>(d.open_trace_rows), kTraceColumns);
    _open_trace = d.open_trace;
  }
  auto snaps = _file.openGroup("snapshots");
  for (const auto& name : snaps.members())
    if (std::stoll(name) >= d.snapshots) snaps.remove(name);
  _file.flush();
}

void RunFile::writeSummary(const std::string& name, double value) {
  _file.reserve(0);
  _file.writeAttribute(name, value);
}
void RunFile::writeSummary(const std::string& name, std::int64_t value) {
  _file.reserve(0);
  _file.writeAttribute(name, value);
}

} // namespace gavel::host
