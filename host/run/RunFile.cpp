#include "host/run/RunFile.hpp"
#include <cstring>
#include <fstream>

namespace gavel {
namespace host {

namespace {

template <class Row>
struct DoubleColumn {
  char const* name;
  char const* unit;
  char const* description;
  double (*get)(Row const&);
};
template <class Row>
struct IntegerColumn {
  char const* name;
  char const* unit;
  char const* description;
  std::int64_t (*get)(Row const&);
};

#define GAVEL_TS(member) [](TimeseriesRow const& r) { return r.state.member; }
const DoubleColumn<TimeseriesRow> kTimeseriesDoubles[] = {
    {"time", "s", "scaled time t since the start of the deviatoric stage", GAVEL_TS(time)},
    {"strain_x", "1", "lateral strain (l_x0 - l_x)/l_x0, compression positive", GAVEL_TS(strain_x)},
    {"strain_y", "1", "axial strain (h_0 - h)/h_0, compression positive", GAVEL_TS(strain_y)},
    {"strain_v", "1", "volumetric strain 1 - V/V_0", GAVEL_TS(strain_v)},
    {"stress_x", "N/m", "lateral wall stress (|F_left| + |F_right|)/(2 l_y)", GAVEL_TS(stress_x)},
    {"stress_y", "N/m", "axial wall stress (|F_bottom| + |F_top|)/(2 l_x)", GAVEL_TS(stress_y)},
    {"porosity", "1", "1 - sum pi r^2 / (l_x l_y)", GAVEL_TS(porosity)},
    {"elastic_energy", "J", "U: strain energy of ball-ball and ball-wall springs",
     GAVEL_TS(elastic_energy)},
    {"kinetic_energy", "J", "E_K at the half step, all disks", GAVEL_TS(kinetic_energy)},
    {"kinetic_energy_gated", "J",
     "the E_K the gate compares with K_h and K_r (loading.gate_energy)",
     GAVEL_TS(kinetic_energy_gate)},
    {"kinetic_energy_onstep", "J", "on-step kinetic energy used in the energy balance",
     GAVEL_TS(kinetic_energy_onstep)},
    {"friction_dissipation", "J", "D_f since the reference state", GAVEL_TS(friction_dissipation)},
    {"damping_dissipation", "J", "D_d (local damping) since the reference state",
     GAVEL_TS(damping_dissipation)},
    {"work_x", "J", "W_x: boundary work of the lateral walls", GAVEL_TS(work_x)},
    {"work_y", "J", "W_y: boundary work of the platens", GAVEL_TS(work_y)},
    {"energy_residual", "J", "(W_x + W_y) - (U - U_0 + D_f + D_d + E_K - E_K0)",
     GAVEL_TS(energy_residual)},
    {"kinetic_reference", "J", "K_D = N <m> (h strain_rate)^2 / 6", GAVEL_TS(kinetic_reference)},
    {"coordination", "1", "Z = 2 C_bb / N (NaN where not observed)",
     [](TimeseriesRow const& r) { return r.coordination; }},
    {"coordination_mechanical", "1",
     "Z_m = (2 C_bb - N_1)/(N - N_0 - N_1) (NaN where not observed)",
     [](TimeseriesRow const& r) { return r.coordination_mechanical; }},
    {"rigidity_ratio", "1", "<delta>/<d> over ball-ball contacts (NaN where not observed)",
     [](TimeseriesRow const& r) { return r.rigidity_ratio; }},
    {"anisotropy", "1", "signed fabric anisotropy 2 (Phi_yy - Phi_xx) (NaN where not observed)",
     [](TimeseriesRow const& r) { return r.anisotropy; }},
};
#undef GAVEL_TS
const IntegerColumn<TimeseriesRow> kTimeseriesIntegers[] = {
    {"step", "1", "step n since the start of the deviatoric stage",
     [](TimeseriesRow const& r) { return r.state.step; }},
    {"driving", "1", "1 while the platens move, 0 while halted",
     [](TimeseriesRow const& r) { return static_cast<std::int64_t>(r.state.driving); }},
};

#define GAVEL_CAT(member) [](CatalogRow const& r) { return r.member; }
const DoubleColumn<CatalogRow> kCatalogDoubles[] = {
    {"time0", "s", "onset time t0: E_K first >= K_h", GAVEL_CAT(time0)},
    {"strain_y0", "1", "axial strain at onset (frozen during the avalanche)", GAVEL_CAT(strain_y0)},
    {"strain_x0", "1", "lateral strain at onset", GAVEL_CAT(strain_x0)},
    {"strain_v0", "1", "volumetric strain at onset", GAVEL_CAT(strain_v0)},
    {"stress_y_minus", "N/m", "sigma_y(t-) = sigma_y(t0)", GAVEL_CAT(stress_y_minus)},
    {"stress_y_plus", "N/m", "sigma_y(t+) = sigma_y(t0 + T)", GAVEL_CAT(stress_y_plus)},
    {"stress_y_resume", "N/m", "sigma_y when driving resumes (t_r)", GAVEL_CAT(stress_y_resume)},
    {"stress_x0", "N/m", "sigma_x at onset", GAVEL_CAT(stress_x0)},
    {"duration", "s", "T: first rebound of U (dU/dt >= 0, samples every n_s steps)",
     GAVEL_CAT(duration)},
    {"duration_stress", "s", "T_sigma: first rebound of sigma_y", GAVEL_CAT(duration_stress)},
    {"energy_drop", "J", "Delta U = U(t0) - U(t0 + T)", GAVEL_CAT(energy_drop)},
    {"stress_drop", "N/m", "Delta sigma_y = sigma_y(t0) - sigma_y(t0 + T_sigma)",
     GAVEL_CAT(stress_drop)},
    {"kinetic_peak", "J", "K = max E_K over [t0, t_r] - K_D(t0), with the gated E_K",
     GAVEL_CAT(kinetic_peak)},
    {"kinetic_max", "J", "max of the gated E_K over [t0, t_r]", GAVEL_CAT(kinetic_max)},
    {"kinetic_reference", "J", "K_D at onset", GAVEL_CAT(kinetic_reference)},
    {"friction_dissipation", "J", "D_f over [t0, t_r]", GAVEL_CAT(friction_dissipation)},
    {"damping_dissipation", "J", "D_d over [t0, t_r]", GAVEL_CAT(damping_dissipation)},
    {"dissipation", "J", "D = D_f + D_d over [t0, t_r]", GAVEL_CAT(dissipation)},
    {"work_x", "J", "W_x over [t0, t0 + T]", GAVEL_CAT(work_x)},
    {"work_x_relax", "J", "W_x over [t0, t_r]", GAVEL_CAT(work_x_relax)},
    {"work_y_relax", "J", "W_y over [t0, t_r] (zero: platens halted)", GAVEL_CAT(work_y_relax)},
    {"energy_drop_squared", "J^2/s", "Delta(U^2) = integral of (dU/dt)^2 over [t0, t0 + T]",
     GAVEL_CAT(energy_drop_squared)},
    {"relaxation_time", "s", "t_r - t0", GAVEL_CAT(relaxation_time)},
    {"elastic_energy0", "J", "U(t0)", GAVEL_CAT(elastic_energy0)},
    {"elastic_energy_resume", "J", "U(t_r)", GAVEL_CAT(elastic_energy_resume)},
    {"kinetic_energy0", "J", "E_K(t0)", GAVEL_CAT(kinetic_energy0)},
    {"energy_residual", "J", "change of the energy-balance residual over [t0, t_r]",
     GAVEL_CAT(energy_residual)},
    {"coordination0", "1", "Z at onset (SES)", GAVEL_CAT(coordination0)},
    {"coordination_mechanical0", "1", "Z_m at onset (SES)", GAVEL_CAT(coordination_mechanical0)},
    {"rigidity_ratio0", "1", "<delta>/<d> at onset (SES)", GAVEL_CAT(rigidity_ratio0)},
    {"anisotropy0", "1", "2 (Phi_yy - Phi_xx) at onset (SES)", GAVEL_CAT(anisotropy0)},
    {"coordination_resume", "1", "Z when driving resumes", GAVEL_CAT(coordination_resume)},
    {"rigidity_ratio_resume", "1", "<delta>/<d> when driving resumes",
     GAVEL_CAT(rigidity_ratio_resume)},
    {"anisotropy_resume", "1", "2 (Phi_yy - Phi_xx) when driving resumes",
     GAVEL_CAT(anisotropy_resume)},
};
#undef GAVEL_CAT
const IntegerColumn<CatalogRow> kCatalogIntegers[] = {
    {"index", "1", "avalanche index, in onset order", [](CatalogRow const& r) { return r.index; }},
    {"step0", "1", "onset step", [](CatalogRow const& r) { return r.step0; }},
    {"step_resume", "1", "step at which driving resumes",
     [](CatalogRow const& r) { return r.step_resume; }},
    {"restart_artefact", "1",
     "1: onset within restart_window steps of a resume with Delta U <= 0 (method spec 8.2)",
     [](CatalogRow const& r) { return r.restart_artefact; }},
};

#define GAVEL_TR(member) [](TraceRow const& r) { return r.member; }
const DoubleColumn<TraceRow> kTraceDoubles[] = {
    {"time", "s", "scaled time", GAVEL_TR(time)},
    {"kinetic_energy", "J", "E_K, all disks", GAVEL_TR(kinetic_energy)},
    {"kinetic_energy_gated", "J", "the E_K the gate compares with K_h and K_r",
     GAVEL_TR(kinetic_energy_gate)},
    {"elastic_energy", "J", "U", GAVEL_TR(elastic_energy)},
    {"friction_dissipation", "J", "D_f since the reference state", GAVEL_TR(friction_dissipation)},
    {"damping_dissipation", "J", "D_d since the reference state", GAVEL_TR(damping_dissipation)},
    {"work_x", "J", "W_x since the reference state", GAVEL_TR(work_x)},
    {"work_y", "J", "W_y since the reference state", GAVEL_TR(work_y)},
    {"stress_y", "N/m", "sigma_y", GAVEL_TR(stress_y)},
    {"strain_y", "1", "eps_y", GAVEL_TR(strain_y)},
    {"kinetic_reference", "J", "K_D", GAVEL_TR(kinetic_reference)},
};
#undef GAVEL_TR
const IntegerColumn<TraceRow> kTraceIntegers[] = {
    {"step", "1", "step", [](TraceRow const& r) { return r.step; }},
    {"driving", "1", "1 while the platens move", [](TraceRow const& r) { return r.driving; }},
};

template <class Row, std::size_t D, std::size_t I>
void makeColumns(hdf5::Group& g, DoubleColumn<Row> const (&doubles)[D],
                 IntegerColumn<Row> const (&integers)[I]) {
  for (auto const& c : integers) g.createColumn<std::int64_t>(c.name, c.unit, c.description);
  for (auto const& c : doubles) g.createColumn<double>(c.name, c.unit, c.description);
}

template <class Row, std::size_t D, std::size_t I>
void appendRows(hdf5::Group& g, std::vector<Row> const& rows, DoubleColumn<Row> const (&doubles)[D],
                IntegerColumn<Row> const (&integers)[I]) {
  if (rows.empty()) return;
  std::vector<std::int64_t> ints(rows.size());
  for (auto const& c : integers) {
    for (std::size_t k = 0; k < rows.size(); ++k) ints[k] = c.get(rows[k]);
    g.openColumn<std::int64_t>(c.name).append(ints);
  }
  std::vector<double> values(rows.size());
  for (auto const& c : doubles) {
    for (std::size_t k = 0; k < rows.size(); ++k) values[k] = c.get(rows[k]);
    g.openColumn<double>(c.name).append(values);
  }
}

template <class Row, std::size_t D, std::size_t I>
void truncateRows(hdf5::Group& g, hsize_t n, DoubleColumn<Row> const (&doubles)[D],
                  IntegerColumn<Row> const (&integers)[I]) {
  for (auto const& c : integers)
    if (g.exists(c.name)) g.openColumn<std::int64_t>(c.name).truncate(n);
  for (auto const& c : doubles)
    if (g.exists(c.name)) g.openColumn<double>(c.name).truncate(n);
  g.writeAttribute("rows", static_cast<std::int64_t>(n));
}

/// Writes a dataset in place when it exists with the same size, else (re)creates it.
template <class T>
void put(hdf5::Group& g, std::string const& name, std::vector<T> const& values, char const* unit,
         char const* description) {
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
void writeWalls(hdf5::Group& g, double const* wall_position) {
  g.writeAttribute("wall_left", wall_position[0]);
  g.writeAttribute("wall_right", wall_position[1]);
  g.writeAttribute("wall_bottom", wall_position[2]);
  g.writeAttribute("wall_top", wall_position[3]);
}

template <class T>
void putBlob(hdf5::Group& g, std::string const& name, T const& value, char const* description) {
  static_assert(std::is_trivially_copyable<T>::value, "blob");
  std::vector<std::int64_t> words((sizeof(T) + 7) / 8, 0);
  std::memcpy(words.data(), &value, sizeof(T));
  put(g, name, words, "1", description);
  g.openDataset(name).writeAttribute("bytes", static_cast<std::int64_t>(sizeof(T)));
}

template <class T>
T getBlob(hdf5::Group const& g, std::string const& name) {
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
std::vector<T> getVector(hdf5::Group const& g, std::string const& name, std::size_t expected) {
  auto v = g.openDataset(name).read<T>();
  if (v.size() != expected)
    throw Error("gavel::RunFile: checkpoint dataset '" + name + "' in " + g.fileName() + " holds " +
                std::to_string(v.size()) + " values, expected " + std::to_string(expected));
  return v;
}

void checkFormat(hdf5::File const& f, std::string const& path) {
  if (!f.hasAttribute("format") || f.readAttribute<std::string>("format") != "gavel-run")
    throw Error("gavel: " + path +
                " is an HDF5 file but not a gavel run file (no root attribute "
                "format = \"gavel-run\")");
  const auto version = f.readAttribute<std::int64_t>("format_version");
  if (version > kRunFormatVersion)
    throw Error("gavel: " + path + " has run-file format version " + std::to_string(version) +
                "; this gavel reads versions up to " + std::to_string(kRunFormatVersion));
}

} // namespace

RunFile RunFile::create(std::string const& path, bool overwrite, RunIdentity const& id,
                        std::string const& config_toml) {
  {
    std::ifstream probe(path);
    if (probe.good() && !overwrite)
      throw Error("gavel run: " + path + " exists; pass --overwrite to replace it, or --resume " +
                  path + " to continue it");
  }
  RunFile rf(hdf5::File::create(path, true), path);
  auto& f = rf._file;
  f.writeAttribute("format", "gavel-run");
  f.writeAttribute("format_version", kRunFormatVersion);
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

void RunFile::createColumns() {
  auto ts = _file.createGroup("timeseries");
  makeColumns(ts, kTimeseriesDoubles, kTimeseriesIntegers);
  ts.writeAttribute("rows", std::int64_t(0));
  auto cat = _file.createGroup("catalog");
  makeColumns(cat, kCatalogDoubles, kCatalogIntegers);
  cat.writeAttribute("rows", std::int64_t(0));
  _file.createGroup("traces");
  _file.createGroup("snapshots");
}

RunFile RunFile::openForResume(std::string const& path) {
  if (!hdf5::File::isHdf5(path))
    throw Error("gavel run --resume: " + path + " is not an HDF5 file (or does not exist)");
  RunFile rf(hdf5::File::open(path, hdf5::Access::ReadWrite), path);
  checkFormat(rf._file, path);
  if (!rf.hasCheckpoint())
    throw Error("gavel run --resume: " + path +
                " holds no checkpoint (the run stopped before its "
                "deviatoric stage began); start it again with gavel run --overwrite");
  return rf;
}

std::string RunFile::configToml() const {
  return _file.openDataset("config/toml").readString();
}

void RunFile::writeSample(SampleRecord const& s) {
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

void RunFile::beginTrace(std::int64_t avalanche, std::vector<TraceRow> const& before) {
  endTrace();
  auto g = _file.requireGroup("traces").createGroup(std::to_string(avalanche));
  makeColumns(g, kTraceDoubles, kTraceIntegers);
  g.writeAttribute("rows", std::int64_t(0));
  g.writeAttribute("avalanche", avalanche);
  _open_trace = avalanche;
  _trace = before;
}

void RunFile::flushTrace() {
  if (_open_trace < 0 || _trace.empty()) return;
  auto g = _file.openGroup("traces/" + std::to_string(_open_trace));
  appendRows(g, _trace, kTraceDoubles, kTraceIntegers);
  g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("step").rows()));
  _trace.clear();
}

void RunFile::endTrace() {
  flushTrace();
  _open_trace = -1;
}

void RunFile::writeSnapshot(std::int64_t k, double strain_y, std::int64_t step,
                            HostParticles const& p, SystemState const& state) {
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
  // contact list: pairs (lower ID, higher ID) that touch, with their normal and tangential forces
  std::vector<std::int64_t> pairs;
  std::vector<double> normal, tangential;
  const int cap = state.capacity;
  for (std::size_t i = 0; i < n; ++i) {
    for (int s = 0; s < state.neighbor_count[i]; ++s) {
      const std::size_t slot = i * cap + s;
      const int j = state.neighbor_partner[slot];
      if (p.id[i] >= state.neighbor_partner_id[slot]) continue;
      const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
      const double overlap = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap <= 0) continue;
      pairs.push_back(p.id[i]);
      pairs.push_back(state.neighbor_partner_id[slot]);
      normal.push_back(overlap);
      tangential.push_back(state.tangential_force[slot]);
    }
  }
  g.writeDataset2D("contacts", pairs.data(), pairs.size() / 2, 2, "1",
                   "touching pairs (lower global ID, higher global ID)");
  g.writeDataset("contact_overlap", normal, "m", "overlap delta of each contact (F_n = k_n delta)");
  g.writeDataset("contact_tangential_force", tangential, "N",
                 "stored tangential force on the lower-ID disk along t = z x n");
  g.writeAttribute("strain_y", strain_y);
  g.writeAttribute("step", step);
  writeWalls(g, state.control.kinematics.wall_position);
  _file.flush();
}

void RunFile::flush() {
  if (!_timeseries.empty()) {
    auto g = _file.openGroup("timeseries");
    appendRows(g, _timeseries, kTimeseriesDoubles, kTimeseriesIntegers);
    g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("step").rows()));
    _timeseries.clear();
  }
  if (!_catalog.empty()) {
    auto g = _file.openGroup("catalog");
    appendRows(g, _catalog, kCatalogDoubles, kCatalogIntegers);
    g.writeAttribute("rows", static_cast<std::int64_t>(g.openDataset("index").rows()));
    _catalog.clear();
  }
  flushTrace();
  _file.flush();
}

bool RunFile::hasCheckpoint() const {
  return _file.isGroup("checkpoint") && _file.openGroup("checkpoint").hasAttribute("current");
}

void RunFile::writeCheckpoint(Checkpoint const& c) {
  flush();
  auto root = _file.requireGroup("checkpoint");
  std::string spare = "slot0";
  if (root.hasAttribute("current") && root.readAttribute<std::string>("current") == "slot0")
    spare = "slot1";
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
  g.writeAttribute("complete", std::int64_t(1));
  _file.flush();
  root.writeAttribute("current", spare);
  root.writeAttribute("step", s.control.step);
  _file.flush();
}

namespace {
SystemState readSystem(hdf5::Group const& g) {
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
  s.capacity = static_cast<int>(g.readAttribute<std::int64_t>("capacity"));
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

hdf5::Group currentSlot(hdf5::File const& f, std::string const& path) {
  auto root = f.openGroup("checkpoint");
  auto g = root.openGroup(root.readAttribute<std::string>("current"));
  if (g.readAttribute<std::int64_t>("complete") != 1)
    throw Error("gavel: the current checkpoint of " + path + " is incomplete");
  return g;
}
} // namespace

Checkpoint RunFile::readCheckpoint() const {
  auto g = currentSlot(_file, _path);
  Checkpoint c;
  c.system = readSystem(g);
  c.recorder = getBlob<AvalancheRecorderState>(g, "recorder");
  c.driver = getBlob<DriverState>(g, "driver");
  const auto rows = g.readAttribute<std::int64_t>("trace_buffer_rows");
  if (g.readAttribute<std::int64_t>("trace_row_bytes") !=
      static_cast<std::int64_t>(sizeof(TraceRow)))
    throw Error("gavel: checkpoint trace rows of " + _path +
                " were written by another gavel version");
  const auto words = g.openDataset("trace_buffer").read<std::int64_t>();
  c.trace_buffer.resize(static_cast<std::size_t>(rows));
  if (rows > 0)
    std::memcpy(static_cast<void*>(c.trace_buffer.data()), words.data(),
                c.trace_buffer.size() * sizeof(TraceRow));
  return c;
}

void RunFile::truncateTo(DriverState const& d) {
  auto ts = _file.openGroup("timeseries");
  truncateRows(ts, static_cast<hsize_t>(d.timeseries_rows), kTimeseriesDoubles,
               kTimeseriesIntegers);
  auto cat = _file.openGroup("catalog");
  truncateRows(cat, static_cast<hsize_t>(d.catalog_rows), kCatalogDoubles, kCatalogIntegers);
  // traces: groups of avalanches that began after the checkpoint go; the one open at the
  // checkpoint goes back to its length then
  auto traces = _file.openGroup("traces");
  for (auto const& name : traces.members()) {
    const std::int64_t k = std::stoll(name);
    if (k >= d.catalog_rows && k != d.open_trace) traces.remove(name);
  }
  if (d.open_trace >= 0 && traces.isGroup(std::to_string(d.open_trace))) {
    auto g = traces.openGroup(std::to_string(d.open_trace));
    truncateRows(g, static_cast<hsize_t>(d.open_trace_rows), kTraceDoubles, kTraceIntegers);
    _open_trace = d.open_trace;
  }
  auto snaps = _file.openGroup("snapshots");
  for (auto const& name : snaps.members())
    if (std::stoll(name) >= d.snapshots) snaps.remove(name);
  _file.flush();
}

void RunFile::writeSummary(std::string const& name, double value) {
  _file.writeAttribute(name, value);
}
void RunFile::writeSummary(std::string const& name, std::int64_t value) {
  _file.writeAttribute(name, value);
}

SystemState readCheckpointState(std::string const& path) {
  if (!hdf5::File::isHdf5(path))
    throw Error("gavel: " + path + " is not an HDF5 file (or does not exist)");
  auto f = hdf5::File::open(path, hdf5::Access::ReadOnly);
  checkFormat(f, path);
  if (!(f.isGroup("checkpoint") && f.openGroup("checkpoint").hasAttribute("current")))
    throw Error("gavel: " + path + " holds no checkpoint");
  return readSystem(currentSlot(f, path));
}

} // namespace host
} // namespace gavel
