#include "host/run/RunFile.hpp"
#include "host/config/Config.hpp"
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gavel::host {

namespace {

/// The writer's binding of the schema's columns (core/RunFileSchema.hpp) to the row types: the
/// value of each column in a row. Names, types, units and descriptions are the schema's; the
/// static_asserts below hold each binding to its table, column for column.
template <class Row>
struct DoubleColumn {
  std::string_view name;
  double (*get)(const Row&);
};
template <class Row>
struct IntegerColumn {
  std::string_view name;
  std::int64_t (*get)(const Row&);
};

#define GAVEL_TS(member) [](const TimeseriesRow& r) { return r.state.member; }
constexpr DoubleColumn<TimeseriesRow> kTimeseriesDoubles[] = {
    {"time", GAVEL_TS(time)},
    {"strain_x", GAVEL_TS(strain_x)},
    {"strain_y", GAVEL_TS(strain_y)},
    {"strain_v", GAVEL_TS(strain_v)},
    {"stress_x", GAVEL_TS(stress_x)},
    {"stress_y", GAVEL_TS(stress_y)},
    {"porosity", GAVEL_TS(porosity)},
    {"elastic_energy", GAVEL_TS(elastic_energy)},
    {"kinetic_energy", GAVEL_TS(kinetic_energy)},
    {"kinetic_energy_gated", GAVEL_TS(kinetic_energy_gate)},
    {"kinetic_energy_onstep", GAVEL_TS(kinetic_energy_onstep)},
    {"friction_dissipation", GAVEL_TS(friction_dissipation)},
    {"damping_dissipation", GAVEL_TS(damping_dissipation)},
    {"work_x", GAVEL_TS(work_x)},
    {"work_y", GAVEL_TS(work_y)},
    {"energy_residual", GAVEL_TS(energy_residual)},
    {"kinetic_reference", GAVEL_TS(kinetic_reference)},
    {"coordination", [](const TimeseriesRow& r) { return r.coordination; }},
    {"coordination_mechanical", [](const TimeseriesRow& r) { return r.coordination_mechanical; }},
    {"rigidity_ratio", [](const TimeseriesRow& r) { return r.rigidity_ratio; }},
    {"anisotropy", [](const TimeseriesRow& r) { return r.anisotropy; }},
};
#undef GAVEL_TS
constexpr IntegerColumn<TimeseriesRow> kTimeseriesIntegers[] = {
    {"step", [](const TimeseriesRow& r) { return r.state.step; }},
    {"driving", [](const TimeseriesRow& r) { return static_cast<std::int64_t>(r.state.driving); }},
};

#define GAVEL_CAT(member) [](const CatalogRow& r) { return r.member; }
constexpr DoubleColumn<CatalogRow> kCatalogDoubles[] = {
    {"time0", GAVEL_CAT(time0)},
    {"strain_y0", GAVEL_CAT(strain_y0)},
    {"strain_x0", GAVEL_CAT(strain_x0)},
    {"strain_v0", GAVEL_CAT(strain_v0)},
    {"stress_y_minus", GAVEL_CAT(stress_y_minus)},
    {"stress_y_plus", GAVEL_CAT(stress_y_plus)},
    {"stress_y_resume", GAVEL_CAT(stress_y_resume)},
    {"stress_x0", GAVEL_CAT(stress_x0)},
    {"duration", GAVEL_CAT(duration)},
    {"duration_stress", GAVEL_CAT(duration_stress)},
    {"energy_drop", GAVEL_CAT(energy_drop)},
    {"stress_drop", GAVEL_CAT(stress_drop)},
    {"kinetic_peak", GAVEL_CAT(kinetic_peak)},
    {"kinetic_max", GAVEL_CAT(kinetic_max)},
    {"kinetic_reference", GAVEL_CAT(kinetic_reference)},
    {"friction_dissipation", GAVEL_CAT(friction_dissipation)},
    {"damping_dissipation", GAVEL_CAT(damping_dissipation)},
    {"dissipation", GAVEL_CAT(dissipation)},
    {"work_x", GAVEL_CAT(work_x)},
    {"work_x_relax", GAVEL_CAT(work_x_relax)},
    {"work_y_relax", GAVEL_CAT(work_y_relax)},
    {"energy_drop_squared", GAVEL_CAT(energy_drop_squared)},
    {"relaxation_time", GAVEL_CAT(relaxation_time)},
    {"elastic_energy0", GAVEL_CAT(elastic_energy0)},
    {"elastic_energy_resume", GAVEL_CAT(elastic_energy_resume)},
    {"kinetic_energy0", GAVEL_CAT(kinetic_energy0)},
    {"energy_residual", GAVEL_CAT(energy_residual)},
    {"coordination0", GAVEL_CAT(coordination0)},
    {"coordination_mechanical0", GAVEL_CAT(coordination_mechanical0)},
    {"rigidity_ratio0", GAVEL_CAT(rigidity_ratio0)},
    {"anisotropy0", GAVEL_CAT(anisotropy0)},
    {"coordination_resume", GAVEL_CAT(coordination_resume)},
    {"rigidity_ratio_resume", GAVEL_CAT(rigidity_ratio_resume)},
    {"anisotropy_resume", GAVEL_CAT(anisotropy_resume)},
};
#undef GAVEL_CAT
constexpr IntegerColumn<CatalogRow> kCatalogIntegers[] = {
    {"index", [](const CatalogRow& r) { return r.index; }},
    {"step0", [](const CatalogRow& r) { return r.step0; }},
    {"step_resume", [](const CatalogRow& r) { return r.step_resume; }},
    {"restart_artefact", [](const CatalogRow& r) { return r.restart_artefact; }},
};

#define GAVEL_TR(member) [](const TraceRow& r) { return r.member; }
constexpr DoubleColumn<TraceRow> kTraceDoubles[] = {
    {"time", GAVEL_TR(time)},
    {"kinetic_energy", GAVEL_TR(kinetic_energy)},
    {"kinetic_energy_gated", GAVEL_TR(kinetic_energy_gate)},
    {"elastic_energy", GAVEL_TR(elastic_energy)},
    {"friction_dissipation", GAVEL_TR(friction_dissipation)},
    {"damping_dissipation", GAVEL_TR(damping_dissipation)},
    {"work_x", GAVEL_TR(work_x)},
    {"work_y", GAVEL_TR(work_y)},
    {"stress_y", GAVEL_TR(stress_y)},
    {"strain_y", GAVEL_TR(strain_y)},
    {"kinetic_reference", GAVEL_TR(kinetic_reference)},
};
#undef GAVEL_TR
constexpr IntegerColumn<TraceRow> kTraceIntegers[] = {
    {"step", [](const TraceRow& r) { return r.step; }},
    {"driving", [](const TraceRow& r) { return r.driving; }},
};

/// How the columns are stored (docs/runs.md, "File sizes"). Each chunk is byte-shuffled and
/// deflated: a column's unfilled rows then cost next to nothing, so a chunk may hold more rows
/// than a small run writes; a chunk that gets rows is compressed anew at every flush, so it stays
/// small. The chunks hold a ci run's time series (1834 rows), catalog (36) and each trace (500
/// to 900) in one; level 1 against 4 and 9 was measured on the ci run.
constexpr hsize_t kTimeseriesChunkRows = 2048; ///< 16 KiB of one column [rows]
constexpr hsize_t kCatalogChunkRows = 256;     ///< 2 KiB [rows]
constexpr hsize_t kTraceChunkRows = 1024;      ///< 8 KiB [rows]
constexpr int kDeflateLevel = 1;

template <class Row>
struct RowBinding {
  const format::Table* table;
  const DoubleColumn<Row>* doubles;
  std::size_t double_count;
  const IntegerColumn<Row>* integers;
  std::size_t integer_count;

  constexpr double (*real(std::string_view name) const)(const Row&) {
    for (std::size_t k = 0; k < double_count; ++k)
      if (doubles[k].name == name) return doubles[k].get;
    return nullptr;
  }
  constexpr std::int64_t (*integer(std::string_view name) const)(const Row&) {
    for (std::size_t k = 0; k < integer_count; ++k)
      if (integers[k].name == name) return integers[k].get;
    return nullptr;
  }
  /// Every column of the table bound once, with the table's type, and no other column.
  constexpr bool exact() const {
    if (table->size != double_count + integer_count) return false;
    for (const format::Column& c : *table)
      if (c.type == format::ColumnType::Float64 ? real(c.name) == nullptr
                                                : integer(c.name) == nullptr)
        return false;
    return true;
  }
};

template <class Row, std::size_t D, std::size_t I>
constexpr RowBinding<Row> bind(const format::Table& table, const DoubleColumn<Row> (&doubles)[D],
                               const IntegerColumn<Row> (&integers)[I]) {
  return {&table, doubles, D, integers, I};
}

constexpr auto kTimeseriesColumns =
    bind(format::kTimeseries, kTimeseriesDoubles, kTimeseriesIntegers);
constexpr auto kCatalogColumns = bind(format::kCatalog, kCatalogDoubles, kCatalogIntegers);
constexpr auto kTraceColumns = bind(format::kTraces, kTraceDoubles, kTraceIntegers);
static_assert(kTimeseriesColumns.exact(),
              "the writer's /timeseries values must match format::kTimeseries column for column");
static_assert(kCatalogColumns.exact(),
              "the writer's /catalog values must match format::kCatalog column for column");
static_assert(kTraceColumns.exact(),
              "the writer's /traces/<k> values must match format::kTraces column for column");

/// The table's columns, created empty in the table's order.
template <class Row>
void makeColumns(hdf5::Group& g, const RowBinding<Row>& binding, hsize_t chunk_rows) {
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name), unit(c.unit), description(c.description);
    if (c.type == format::ColumnType::Int64)
      g.createColumn<std::int64_t>(name, unit, description, chunk_rows, kDeflateLevel);
    else
      g.createColumn<double>(name, unit, description, chunk_rows, kDeflateLevel);
  }
}

template <class Row>
void appendRows(hdf5::Group& g, const std::vector<Row>& rows, const RowBinding<Row>& binding) {
  if (rows.empty()) return;
  std::vector<std::int64_t> ints(rows.size());
  std::vector<double> values(rows.size());
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name);
    if (c.type == format::ColumnType::Int64) {
      const auto get = binding.integer(c.name);
      for (std::size_t k = 0; k < rows.size(); ++k) ints[k] = get(rows[k]);
      g.openColumn<std::int64_t>(name).append(ints);
    } else {
      const auto get = binding.real(c.name);
      for (std::size_t k = 0; k < rows.size(); ++k) values[k] = get(rows[k]);
      g.openColumn<double>(name).append(values);
    }
  }
}

template <class Row>
void truncateRows(hdf5::Group& g, hsize_t n, const RowBinding<Row>& binding) {
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name);
    if (!g.exists(name)) continue;
    if (c.type == format::ColumnType::Int64)
      g.openColumn<std::int64_t>(name).truncate(n);
    else
      g.openColumn<double>(name).truncate(n);
  }
  g.writeAttribute("rows", static_cast<std::int64_t>(n));
}

/// Writes a dataset in place when it exists with the same size, else (re)creates it.
template <class T>
void put(hdf5::Group& g, const std::string& name, const std::vector<T>& values, const char* unit,
         const char* description) {
  if (g.isDataset(name)) {
    auto d = g.openDataset(name);
    hsize_t total = 1;
    for (hsize_t e : d.shape()) total *= e;
    if (total == values.size() && d.shape().size() == 1) {
      d.overwrite(values.data(), values.size());
      return;
    }
    g.remove(name);
  }
  g.writeDataset(name, values, unit, description);
}

/// Wall positions [m] as attributes wall_left, wall_right, wall_bottom, wall_top (`gavel export`
/// puts its walls there).
void writeWalls(hdf5::Group& g, const double* wall_position) {
  g.writeAttribute("wall_left", wall_position[0]);
  g.writeAttribute("wall_right", wall_position[1]);
  g.writeAttribute("wall_bottom", wall_position[2]);
  g.writeAttribute("wall_top", wall_position[3]);
}

template <class T>
void putBlob(hdf5::Group& g, const std::string& name, T const& value, const char* description) {
  static_assert(std::is_trivially_copyable<T>::value, "blob");
  std::vector<std::int64_t> words((sizeof(T) + 7) / 8, 0);
  std::memcpy(words.data(), &value, sizeof(T));
  put(g, name, words, "1", description);
  g.openDataset(name).writeAttribute("bytes", static_cast<std::int64_t>(sizeof(T)));
}

template <class T>
T getBlob(const hdf5::Group& g, const std::string& name) {
  auto d = g.openDataset(name);
  const auto bytes = d.readAttribute<std::int64_t>("bytes");
  if (bytes != static_cast<std::int64_t>(sizeof(T)))
    throw Error("gavel::RunFile: checkpoint entry '" + name + "' in " + g.fileName() + " has " +
                std::to_string(bytes) + " bytes, this build expects " + std::to_string(sizeof(T)) +
                " (written by another gavel version; resume it with that version)");
  const auto words = d.read<std::int64_t>();
  T value;
  std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));
  return value;
}

template <class T>
std::vector<T> getVector(const hdf5::Group& g, const std::string& name, std::size_t expected) {
  auto v = g.openDataset(name).read<T>();
  if (v.size() != expected)
    throw Error("gavel::RunFile: checkpoint dataset '" + name + "' in " + g.fileName() + " holds " +
                std::to_string(v.size()) + " values, expected " + std::to_string(expected));
  return v;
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
    , _failed(other._failed) {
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
  if (!hdf5::File::isHdf5(path))
    throw Error("gavel run --resume: " + path + " is not an HDF5 file (or does not exist)");
  FileLock lock = FileLock::acquire(path, FileLock::Mode::Exclusive, "gavel run --resume");
  RunFile rf(hdf5::File::open(path, hdf5::Access::ReadWrite), path, std::move(lock));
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
}

namespace {
SystemState readSystem(const hdf5::Group& g) {
  SystemState s;
  const std::size_t n = g.openDataset("radius").rows();
  auto& p = s.particles;
  p.x = getVector<double>(g, "x", n);
  p.y = getVector<double>(g, "y", n);
  p.vx = getVector<double>(g, "vx", n);
  p.vy = getVector<double>(g, "vy", n);
  p.omega = getVector<double>(g, "omega", n);
  p.radius = getVector<double>(g, "radius", n);
  p.mass = getVector<double>(g, "mass", n);
  p.inertia = getVector<double>(g, "inertia", n);
  p.fx = getVector<double>(g, "fx", n);
  p.fy = getVector<double>(g, "fy", n);
  p.torque = getVector<double>(g, "torque", n);
  p.id = getVector<int>(g, "id", n);
  s.reference_x = getVector<double>(g, "reference_x", n);
  s.reference_y = getVector<double>(g, "reference_y", n);
  s.reference_radius = getVector<double>(g, "reference_radius", n);
  const auto capacity = g.readAttribute<std::int64_t>("capacity");
  if (capacity < 1 || capacity > 4096)
    throw Error("attribute 'capacity' must be in [1, 4096], got " + std::to_string(capacity));
  s.capacity = static_cast<int>(capacity);
  const std::size_t slots = n * static_cast<std::size_t>(s.capacity);
  s.neighbor_count = getVector<int>(g, "neighbor_count", n);
  s.neighbor_partner = getVector<int>(g, "neighbor_partner", slots);
  s.neighbor_partner_id = getVector<int>(g, "neighbor_partner_id", slots);
  s.tangential_force = getVector<double>(g, "tangential_force", slots);
  s.control = getBlob<kernels::ControlState>(g, "control");
  s.friction = g.readAttribute<double>("friction");
  s.damping.translational = g.readAttribute<double>("damping_translational");
  s.damping.rotational = g.readAttribute<double>("damping_rotational");
  s.mean_diameter = g.readAttribute<double>("mean_diameter");
  s.rebuilds = g.readAttribute<std::int64_t>("rebuilds");
  return s;
}

std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

/// Throws "what must be ..., got ..." (the caller adds the slot and file).
void require(bool ok, const std::string& what) {
  if (!ok) throw Error(what);
}

template <class T>
void requireFinite(const std::vector<T>& v, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(static_cast<double>(v[i])))
      throw Error("dataset '" + name + "' must be finite, got " + number(v[i]) + " at index " +
                  std::to_string(i));
}

void requireFinite(double x, const std::string& name) {
  require(std::isfinite(x), "'" + name + "' must be finite, got " + number(x));
}

/// Shapes, finiteness and ranges of a system state on its own.
void checkSystem(const SystemState& s) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  require(n >= 2, "it must hold at least 2 particles, got " + std::to_string(n));
  requireFinite(p.x, "x");
  requireFinite(p.y, "y");
  requireFinite(p.vx, "vx");
  requireFinite(p.vy, "vy");
  requireFinite(p.omega, "omega");
  requireFinite(p.fx, "fx");
  requireFinite(p.fy, "fy");
  requireFinite(p.torque, "torque");
  requireFinite(s.reference_x, "reference_x");
  requireFinite(s.reference_y, "reference_y");
  requireFinite(s.tangential_force, "tangential_force");
  for (std::size_t i = 0; i < n; ++i) {
    require(p.radius[i] > 0 && std::isfinite(p.radius[i]),
            "dataset 'radius' must be positive and finite, got " + number(p.radius[i]) +
                " at index " + std::to_string(i));
    require(p.mass[i] > 0 && std::isfinite(p.mass[i]),
            "dataset 'mass' must be positive and finite, got " + number(p.mass[i]) + " at index " +
                std::to_string(i));
    require(p.inertia[i] > 0 && std::isfinite(p.inertia[i]),
            "dataset 'inertia' must be positive and finite, got " + number(p.inertia[i]) +
                " at index " + std::to_string(i));
    require(s.reference_radius[i] > 0 && std::isfinite(s.reference_radius[i]),
            "dataset 'reference_radius' must be positive and finite, got " +
                number(s.reference_radius[i]) + " at index " + std::to_string(i));
  }
  std::vector<char> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int id = p.id[i];
    require(id >= 0 && static_cast<std::size_t>(id) < n && !seen[static_cast<std::size_t>(id)],
            "dataset 'id' must be a permutation of 0.." + std::to_string(n - 1) + ", got " +
                std::to_string(id) + " at index " + std::to_string(i));
    seen[static_cast<std::size_t>(id)] = 1;
  }
  const auto cap = static_cast<std::size_t>(s.capacity);
  for (std::size_t i = 0; i < n; ++i) {
    const int count = s.neighbor_count[i];
    require(count >= 0 && count <= s.capacity,
            "dataset 'neighbor_count' must be in [0, capacity = " + std::to_string(s.capacity) +
                "], got " + std::to_string(count) + " at index " + std::to_string(i));
    for (int k = 0; k < count; ++k) {
      const std::size_t slot = i * cap + static_cast<std::size_t>(k);
      const int j = s.neighbor_partner[slot];
      require(j >= 0 && static_cast<std::size_t>(j) < n && static_cast<std::size_t>(j) != i,
              "dataset 'neighbor_partner' must hold another particle's index in [0, " +
                  std::to_string(n) + "), got " + std::to_string(j) + " at slot " +
                  std::to_string(slot));
      require(s.neighbor_partner_id[slot] == p.id[static_cast<std::size_t>(j)],
              "dataset 'neighbor_partner_id' must hold the partner's ID " +
                  std::to_string(p.id[static_cast<std::size_t>(j)]) + ", got " +
                  std::to_string(s.neighbor_partner_id[slot]) + " at slot " + std::to_string(slot));
    }
  }
  const auto& c = s.control;
  const auto& w = c.kinematics.wall_position;
  for (int k = 0; k < kernels::kWallCount; ++k) {
    requireFinite(w[k], "control: wall position");
    requireFinite(c.wall_velocity[k], "control: wall velocity");
    requireFinite(c.wall_force[k], "control: wall force");
    requireFinite(c.work[k].sum, "control: wall work");
    require(c.wall_mode[k] >= 0 && c.wall_mode[k] <= 8,
            "control: wall mode must be a small non-negative integer, got " +
                std::to_string(c.wall_mode[k]));
  }
  require(w[kernels::kLeft] < w[kernels::kRight] && w[kernels::kBottom] < w[kernels::kTop],
          "control: the walls must enclose a box (left < right, bottom < top), got x " +
              number(w[kernels::kLeft]) + " .. " + number(w[kernels::kRight]) + ", y " +
              number(w[kernels::kBottom]) + " .. " + number(w[kernels::kTop]));
  require(c.kinematics.dt > 0 && std::isfinite(c.kinematics.dt),
          "control: the timestep must be positive and finite, got " + number(c.kinematics.dt));
  require(c.step >= 0, "control: the step must be >= 0, got " + std::to_string(c.step));
  requireFinite(c.time.sum, "control: time");
  requireFinite(c.friction_dissipation.sum, "control: friction dissipation");
  requireFinite(c.damping_dissipation.sum, "control: damping dissipation");
  requireFinite(c.elastic_energy, "control: elastic energy");
  requireFinite(c.kinetic_energy, "control: kinetic energy");
  require(c.driving == 0 || c.driving == 1,
          "control: 'driving' must be 0 or 1, got " + std::to_string(c.driving));
  require(std::isfinite(s.friction) && s.friction >= 0,
          "attribute 'friction' must be finite and >= 0, got " + number(s.friction));
  require(s.mean_diameter > 0 && std::isfinite(s.mean_diameter),
          "attribute 'mean_diameter' must be positive, got " + number(s.mean_diameter));
}

/// The driver and recorder against the file's columns and the system.
void checkDriver(const Checkpoint& c, const hdf5::File& f) {
  const auto& d = c.driver;
  const auto rows = [&f](const std::string& p) {
    return f.isDataset(p) ? static_cast<std::int64_t>(f.openDataset(p).rows()) : 0;
  };
  const std::int64_t ts = rows("timeseries/step"), cat = rows("catalog/index");
  require(d.timeseries_rows >= 0 && d.timeseries_rows <= ts,
          "driver: timeseries rows must be in [0, " + std::to_string(ts) +
              "] (the rows in /timeseries), got " + std::to_string(d.timeseries_rows));
  require(d.catalog_rows >= 0 && d.catalog_rows <= cat,
          "driver: catalog rows must be in [0, " + std::to_string(cat) +
              "] (the rows in /catalog), got " + std::to_string(d.catalog_rows));
  const auto snapshots = static_cast<std::int64_t>(
      f.isGroup("snapshots") ? f.openGroup("snapshots").members().size() : 0);
  require(d.snapshots >= 0 && d.snapshots <= snapshots, "driver: snapshots must be in [0, " +
                                                            std::to_string(snapshots) + "], got " +
                                                            std::to_string(d.snapshots));
  require(d.open_trace >= -1,
          "driver: the open trace must be >= -1, got " + std::to_string(d.open_trace));
  if (d.open_trace >= 0) {
    const std::string trace = "traces/" + std::to_string(d.open_trace) + "/step";
    require(f.isDataset(trace), "driver: the open trace /" + trace + " is not in the file");
    require(d.open_trace_rows >= 0 && d.open_trace_rows <= rows(trace),
            "driver: the open trace's rows must be in [0, " + std::to_string(rows(trace)) +
                "], got " + std::to_string(d.open_trace_rows));
  }
  for (double x : {d.reference_height, d.reference_width, d.reference_area, d.solid_area})
    require(x > 0 && std::isfinite(x),
            "driver: the reference box (h0, l_x0, V0, solid area) must be positive and finite, "
            "got " +
                number(x));
  for (double x : {d.elastic_energy0, d.kinetic_energy0, d.servo_error_max, d.servo_error_sum2,
                   d.work_total_max, d.residual_max, d.last.strain_y, d.last.time})
    requireFinite(x, "driver: accumulated value");
  require(d.finished == 0 || d.finished == 1,
          "driver: 'finished' must be 0 or 1, got " + std::to_string(d.finished));
  require(d.seen_any == 0 || d.seen_any == 1,
          "driver: 'seen_any' must be 0 or 1, got " + std::to_string(d.seen_any));
  require(d.servo_error_samples >= 0, "driver: servo error samples must be >= 0");
  require(d.last.step >= 0 && d.last.step <= c.system.control.step,
          "driver: the last step consumed must be in [0, " + std::to_string(c.system.control.step) +
              "], got " + std::to_string(d.last.step));
  const auto& r = c.recorder;
  require(r.next_index >= d.catalog_rows && r.next_index <= d.catalog_rows + 1,
          "recorder: the next avalanche index must be the catalog rows " +
              std::to_string(d.catalog_rows) + " (or one more while one is measured), got " +
              std::to_string(r.next_index));
  require(r.active == 0 || r.active == 1,
          "recorder: 'active' must be 0 or 1, got " + std::to_string(r.active));
}

Checkpoint readSlot(const hdf5::Group& root, const std::string& name, const hdf5::File& f) {
  auto g = root.openGroup(name);
  require(g.hasAttribute("complete") && g.readAttribute<std::int64_t>("complete") == 1,
          "it is incomplete (a checkpoint was being written)");
  Checkpoint c;
  c.slot = name;
  c.system = readSystem(g);
  c.recorder = getBlob<AvalancheRecorderState>(g, "recorder");
  c.driver = getBlob<DriverState>(g, "driver");
  const auto rows = g.readAttribute<std::int64_t>("trace_buffer_rows");
  if (g.readAttribute<std::int64_t>("trace_row_bytes") !=
      static_cast<std::int64_t>(sizeof(TraceRow)))
    throw Error("its trace rows were written by another gavel version");
  const auto words = g.openDataset("trace_buffer").read<std::int64_t>();
  require(rows >= 0 && static_cast<std::size_t>(rows) * sizeof(TraceRow) <= words.size() * 8,
          "attribute 'trace_buffer_rows' must be in [0, " +
              std::to_string(words.size() * 8 / sizeof(TraceRow)) + "], got " +
              std::to_string(rows));
  c.trace_buffer.resize(static_cast<std::size_t>(rows));
  if (rows > 0)
    std::memcpy(static_cast<void*>(c.trace_buffer.data()), words.data(),
                c.trace_buffer.size() * sizeof(TraceRow));
  if (g.hasAttribute("physics_toml")) c.physics_toml = g.readAttribute<std::string>("physics_toml");
  checkSystem(c.system);
  require(!g.hasAttribute("step") || g.readAttribute<std::int64_t>("step") == c.system.control.step,
          "its attribute 'step' does not match the step of its controller state");
  checkDriver(c, f);
  return c;
}

/// The state against the configuration the run continues with.
void checkAgainstConfig(const Checkpoint& c, const Config& config) {
  const auto& s = c.system;
  const auto n = static_cast<std::int64_t>(s.particles.size());
  require(n == config.sample.particles, "it holds " + std::to_string(n) +
                                            " particles, /config/toml says sample.particles = " +
                                            std::to_string(config.sample.particles));
  require(s.friction == config.contact.friction,
          "its friction " + number(s.friction) + " differs from contact.friction = " +
              number(config.contact.friction) + " in /config/toml");
  require(s.damping.translational == config.damping.alpha,
          "its local damping " + number(s.damping.translational) +
              " differs from damping.alpha = " + number(config.damping.alpha) + " in /config/toml");
  require(s.control.strain_rate == config.loading.strain_rate,
          "its strain rate " + number(s.control.strain_rate) +
              " differs from loading.strain_rate = " + number(config.loading.strain_rate) +
              " in /config/toml");
  if (!c.physics_toml.empty()) {
    const std::string now = physicsToml(config);
    if (now != c.physics_toml) {
      // name the keys: the lines that differ
      std::istringstream a(c.physics_toml), b(now);
      std::string la, lb, keys;
      while (std::getline(a, la) && std::getline(b, lb))
        if (la != lb) keys += (keys.empty() ? "" : ", ") + la.substr(0, la.find(" = "));
      throw Error(
          "/config/toml no longer matches the physics it was written with (changed: " +
          (keys.empty() ? std::string("the key set") : keys) +
          "); only loading.until_strain, loading.max_avalanches, run.backend, run.step_kernel and "
          "output.* may change on resume");
    }
  }
}

hdf5::Group currentSlot(const hdf5::File& f, const std::string& path) {
  auto root = f.openGroup("checkpoint");
  auto g = root.openGroup(root.readAttribute<std::string>("current"));
  if (g.readAttribute<std::int64_t>("complete") != 1)
    throw Error("gavel: the current checkpoint of " + path + " is incomplete");
  return g;
}
} // namespace

bool changeableOnResume(const std::string& key) {
  return key == "loading.until_strain" || key == "loading.max_avalanches" ||
         key.rfind("output.", 0) == 0 || key == "run.backend" || key == "run.step_kernel";
}

std::string physicsToml(const Config& config) {
  std::string text;
  std::istringstream lines(config.toToml());
  std::string line;
  std::string section;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto equals = line.find(" = ");
    if (equals == std::string::npos) continue;
    std::string key = line.substr(0, line.find_first_of(" =")), value = line.substr(equals + 3);
    const auto comment = value.find("  # [");
    if (comment != std::string::npos) value = value.substr(0, comment);
    while (!value.empty() && value.back() == ' ') value.pop_back();
    const std::string full = section + "." + key;
    if (!changeableOnResume(full)) text += full + " = " + value + "\n";
  }
  return text;
}

Checkpoint readValidCheckpoint(const hdf5::File& f, const std::string& path, const Config& config,
                               std::vector<std::string>* skipped) {
  if (!(f.isGroup("checkpoint") && f.openGroup("checkpoint").hasAttribute("current")))
    throw Error("gavel: " + path + " holds no checkpoint");
  auto root = f.openGroup("checkpoint");
  std::string current = root.readAttribute<std::string>("current");
  // newest first: the current slot, then the other one
  std::vector<std::string> order = {current, current == "slot0" ? "slot1" : "slot0"};
  std::string problems;
  for (const auto& name : order) {
    if (!root.isGroup(name)) continue;
    try {
      Checkpoint c = readSlot(root, name, f);
      checkAgainstConfig(c, config);
      return c;
    } catch (const Error& e) {
      const std::string line =
          "/checkpoint/" + name + " of " + path + " is not usable: " + e.what();
      problems += "\n  " + line;
      if (skipped) skipped->push_back(line);
    }
  }
  throw Error("gavel: " + path + " holds no usable checkpoint:" + problems);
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

SystemState readCheckpointState(const hdf5::File& f, const std::string& path) {
  if (!(f.isGroup("checkpoint") && f.openGroup("checkpoint").hasAttribute("current")))
    throw Error("gavel: " + path + " holds no checkpoint");
  SystemState s = readSystem(currentSlot(f, path));
  try {
    checkSystem(s);
  } catch (const Error& e) {
    throw Error("gavel: the current checkpoint of " + path + " is damaged: " + e.what());
  }
  return s;
}

} // namespace gavel::host
