#include "host/run/Checkpoint.hpp"
#include "host/config/Config.hpp"
#include "host/run/Blob.hpp"
#include <cmath>
#include <cstring>
#include <sstream>

namespace gavel::host {

namespace {
using detail::getBlob;
using detail::getVector;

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
  for (int k = 0; k < kernels::kDissipationChannels; ++k)
    requireFinite(c.dissipated[k].sum,
                  std::string("control: ") + kernels::kDissipationNames[k] + " dissipation");
  requireFinite(c.energy.elastic_energy, "control: elastic energy");
  requireFinite(c.energy.kinetic_energy, "control: kinetic energy");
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
      throw Error("/config/toml no longer matches the physics it was written with (changed: " +
                  (keys.empty() ? std::string("the key set") : keys) + "); only " +
                  changeableOnResumeKeys() + " may change on resume");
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

namespace {
/// The keys that may change on resume, and the section all of whose keys may ("output.").
constexpr const char* kChangeableKeys[] = {"loading.until_strain", "loading.max_avalanches",
                                           "run.backend", "run.step_kernel", "run.resident_teams"};
constexpr const char* kChangeableSection = "output.";
} // namespace

bool changeableOnResume(const std::string& key) {
  if (key.rfind(kChangeableSection, 0) == 0) return true;
  for (const char* k : kChangeableKeys)
    if (key == k) return true;
  return false;
}

std::string changeableOnResumeKeys() {
  std::string words;
  for (const char* k : kChangeableKeys) words += std::string(k) + ", ";
  words.resize(words.size() - 2);
  return words + " and " + kChangeableSection + "*";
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
