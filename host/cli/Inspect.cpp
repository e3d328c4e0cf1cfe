#include "host/cli/Inspect.hpp"
#include "host/Error.hpp"
#include "host/config/Config.hpp"
#include "host/io/FileLock.hpp"
#include "host/io/Hdf5.hpp"
#include "host/run/RunFile.hpp"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace gavel {
namespace host {

namespace {

/// The run file, read under a shared lock (held in `lock`): a file a run is writing is refused.
hdf5::File openRun(std::string const& path, std::string const& who, FileLock& lock) {
  if (!hdf5::File::isHdf5(path))
    throw Error("gavel: " + path + " is not an HDF5 file (or does not exist)");
  lock = FileLock::acquire(path, FileLock::Mode::Shared, who);
  auto f = hdf5::File::open(path, hdf5::Access::ReadOnly);
  if (!f.hasAttribute("format") || f.readAttribute<std::string>("format") != "gavel-run")
    throw Error(
        "gavel: " + path +
        " is an HDF5 file but not a gavel run file (no root attribute format = \"gavel-run\")");
  return f;
}

template <class T>
std::string attr(hdf5::Object const& o, std::string const& name) {
  if (!o.hasAttribute(name)) return "-";
  std::ostringstream s;
  s << std::setprecision(6) << o.readAttribute<T>(name);
  return s.str();
}

std::int64_t rows(hdf5::File const& f, std::string const& group, std::string const& column) {
  const std::string p = group + "/" + column;
  return f.isDataset(p) ? static_cast<std::int64_t>(f.openDataset(p).rows()) : 0;
}

/// What `gavel export` writes, sorted by global ID.
struct ExportedState {
  std::vector<double> x, y, vx, vy, omega, radius, mass; ///< [m], [m/s], [rad/s], [m], [kg]
  std::vector<std::int64_t> id;                          ///< gavel's global IDs (0-based)
  double walls[4] = {0, 0, 0, 0};                        ///< left, right, bottom, top [m]
  bool walls_measured = true; ///< false: the disks' bounding box stands in for the walls
  std::string source;         ///< file and state, for the headers
};

/// The contact law and integration parameters a LAMMPS input deck needs.
struct ExportedLaw {
  double normal_stiffness = 0, tangential_stiffness = 0, wall_stiffness = 0; ///< [N/m]
  double friction = 0;                                                       ///< mu [1]
  double damping = 0;  ///< gavel's local damping alpha, which LAMMPS 20220106 lacks [1]
  double timestep = 0; ///< [s]
  double skin = 0;     ///< Verlet skin [m]
};

/// The exported IDs are gavel's global IDs plus one in every format: LAMMPS needs IDs >= 1,
/// and one convention lets a row of an .xyz file be matched with an atom of a LAMMPS run.
std::int64_t exportedId(std::int64_t global_id) {
  return global_id + 1;
}

ExportedLaw exportedContactLaw(hdf5::File const& f, std::string const& from) {
  const Config config =
      Config::fromToml(f.openDataset("config/toml").readString(), f.fileName() + ":/config/toml");
  ExportedLaw law;
  law.normal_stiffness = config.contact.normal_stiffness;
  law.tangential_stiffness = config.contact.tangential_stiffness;
  law.wall_stiffness = config.contact.wall_stiffness;
  law.friction = config.contact.friction; // the deviatoric stage's mu, also after preparation
  law.damping = config.damping.alpha;
  law.skin = config.neighbor.skin;
  if (from == "checkpoint") {
    const SystemState s = readCheckpointState(f, f.fileName());
    law.friction = s.friction;
    law.damping = s.damping.translational;
    law.timestep = s.control.kinematics.dt;
  } else {
    law.timestep = f.openGroup("sample").readAttribute<double>("timestep");
  }
  return law;
}

/// atom_style sphere: LAMMPS (20220106 and upstream's AtomVecSphere::data_atom_post) turns the
/// density column into a mass as 4/3 pi r^3 rho in 2D as in 3D, so the column holds
/// m / (4/3 pi r^3) and LAMMPS' masses equal gavel's (m = rho_s pi r^2, unit thickness) to
/// rounding. Beside the data file an input deck (`<stem>.in`) with gavel's contact law, walls
/// and timestep.
void writeLammps(ExportedState const& s, ExportedLaw const& law, std::string const& out) {
  constexpr double pi = 3.14159265358979323846; // LAMMPS' MY_PI
  const std::size_t n = s.radius.size();
  double r_max = 0;
  for (double r : s.radius) r_max = std::max(r_max, r);
  const double margin = 4.0 * r_max; // an atom beyond a fixed ('f') boundary is lost
  {
    std::ofstream o(out);
    if (!o) throw Error("gavel export: cannot write " + out);
    o << std::setprecision(17);
    o << "LAMMPS data file written by gavel from " << s.source
      << ", SI units, 2D; atom ID = gavel global ID + 1\n\n"
      << n << " atoms\n1 atom types\n\n"
      << s.walls[0] - margin << " " << s.walls[1] + margin << " xlo xhi\n"
      << s.walls[2] - margin << " " << s.walls[3] + margin << " ylo yhi\n"
      << "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < n; ++i) {
      const double r = s.radius[i];
      o << exportedId(s.id[i]) << " 1 " << 2 * r << " " << s.mass[i] / (4.0 / 3.0 * pi * r * r * r)
        << " " << s.x[i] << " " << s.y[i] << " 0\n";
    }
    o << "\nVelocities\n\n";
    for (std::size_t i = 0; i < n; ++i)
      o << exportedId(s.id[i]) << " " << s.vx[i] << " " << s.vy[i] << " 0 0 0 " << s.omega[i]
        << "\n";
    if (!o.flush()) throw Error("gavel export: writing " + out + " failed");
  }
  const std::string deck = lammpsDeckPath(out);
  const std::string data_name = std::filesystem::path(out).filename().string();
  double total_mass = 0;
  for (double m : s.mass) total_mass += m;
  std::ofstream o(deck);
  if (!o) throw Error("gavel export: cannot write " + deck);
  o << std::setprecision(17);
  o << "# LAMMPS input written by gavel from " << s.source << ".\n"
    << "#   lmp -in " << std::filesystem::path(deck).filename().string()
    << " [-var steps S] [-var thermo_every K] [-var data FILE]\n"
    << "# gavel's law: F_n = k_n delta, an incremental tangential spring k_t capped at mu F_n, no\n"
    << "# dashpots (pair gran/hooke/history with gamma_n = gamma_t = 0); frictionless walls with\n"
    << "# F_n = k_w delta (fix wall/gran hooke, xmu = 0); disks with I = m r^2 / 2\n"
    << "# (fix nve/sphere disc). Not carried over: the tangential-spring history of the contacts\n"
    << "# (a data file has no place for it; LAMMPS starts every contact at zero shear), gavel's\n"
    << "# local damping alpha = " << std::setprecision(6) << law.damping << std::setprecision(17)
    << " (LAMMPS 20220106 has no Cundall damping), and the\n"
    << "# servo and platen motion (the walls stay where they are). gavel's velocities are the\n"
    << "# leapfrog half-step ones; LAMMPS takes them as the velocities at step 0.\n"
    << (s.walls_measured ? ""
                         : "# The run file holds no wall positions for this state: the walls are "
                           "the disks' bounding box.\n")
    << "variable        data index " << data_name << "\n"
    << "variable        steps index 0\n"
    << "variable        thermo_every index 100\n"
    << "variable        gavel_mass equal " << total_mass << "  # sum of gavel's masses [kg]\n\n"
    << "units           si\n"
    << "dimension       2\n"
    << "boundary        f f p\n"
    << "atom_style      sphere\n"
    << "atom_modify     map array\n"
    << "comm_modify     vel yes\n"
    << "read_data       ${data}\n\n"
    << "pair_style      gran/hooke/history " << law.normal_stiffness << " "
    << law.tangential_stiffness << " 0.0 0.0 " << law.friction << " 0\n"
    << "pair_coeff      * *\n"
    << "neighbor        " << law.skin << " bin\n"
    << "neigh_modify    delay 0 every 1 check yes\n"
    << "fix             walls_x all wall/gran hooke " << law.wall_stiffness << " "
    << law.wall_stiffness << " 0.0 0.0 0.0 0 xplane " << s.walls[0] << " " << s.walls[1] << "\n"
    << "fix             walls_y all wall/gran hooke " << law.wall_stiffness << " "
    << law.wall_stiffness << " 0.0 0.0 0.0 0 yplane " << s.walls[2] << " " << s.walls[3] << "\n"
    << "fix             integrate all nve/sphere disc\n"
    << "fix             plane all enforce2d\n"
    << "timestep        " << law.timestep << "\n\n"
    << "# kinetic energies [J] (rotational of disks, I = m r^2 / 2: erotate/sphere would take a\n"
    << "# sphere's 2/5), disk-disk contacts, total mass / gavel's, and the areal density\n"
    << "# m / (pi r^2) of every disk (min, max) [kg/m^2]\n"
    << "compute         translational all ke\n"
    << "compute         disk_radius_spin all property/atom radius omegaz\n"
    << "variable        rotational_per_disk atom "
       "0.25*mass*c_disk_radius_spin[1]^2*c_disk_radius_spin[2]^2\n"
    << "compute         rotational all reduce sum v_rotational_per_disk\n"
    << "compute         contacts_per_disk all contact/atom\n"
    << "compute         contact_sum all reduce sum c_contacts_per_disk\n"
    << "variable        contacts equal c_contact_sum/2\n"
    << "variable        mass_ratio equal mass(all)/${gavel_mass}\n"
    << "variable        areal_density atom mass/(PI*c_disk_radius_spin[1]^2)\n"
    << "compute         density_min all reduce min v_areal_density\n"
    << "compute         density_max all reduce max v_areal_density\n"
    << "thermo_style    custom step atoms c_translational c_rotational v_contacts v_mass_ratio "
       "c_density_min c_density_max\n"
    << "thermo_modify   norm no lost error format float %.16e\n"
    << "thermo          ${thermo_every}\n"
    << "run             ${steps}\n";
  if (!o.flush()) throw Error("gavel export: writing " + deck + " failed");
}

/// Extended XYZ (OVITO): one frame, the box of the walls, IDs as in the LAMMPS export.
void writeXyz(ExportedState const& s, std::string const& out) {
  std::ofstream o(out);
  if (!o) throw Error("gavel export: cannot write " + out);
  o << std::setprecision(17);
  const std::size_t n = s.radius.size();
  o << n << "\n"
    << "Lattice=\"" << s.walls[1] - s.walls[0] << " 0 0 0 " << s.walls[3] - s.walls[2]
    << " 0 0 0 0.002\" Origin=\"" << s.walls[0] << " " << s.walls[2]
    << " -0.001\" Properties=id:I:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1"
    << " pbc=\"F F F\" Comment=\"gavel " << s.source << "; id = gavel global ID + 1\"\n";
  for (std::size_t i = 0; i < n; ++i)
    o << exportedId(s.id[i]) << " " << s.x[i] << " " << s.y[i] << " 0 " << s.radius[i] << " "
      << s.vx[i] << " " << s.vy[i] << " 0 " << s.omega[i] << "\n";
  if (!o.flush()) throw Error("gavel export: writing " + out + " failed");
}

/// An output that is not one of the inputs, and replaces an existing file only when asked to.
void checkExportTarget(std::string const& input, std::string const& out, bool overwrite) {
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

} // namespace

std::string lammpsDeckPath(std::string const& data_file) {
  std::filesystem::path p(data_file);
  if (p.extension() == ".data") return p.replace_extension(".in").string();
  return data_file + ".in";
}

void printRunInfo(std::string const& path) {
  FileLock lock;
  auto f = openRun(path, "gavel info", lock);
  std::cout << path << ": gavel run file, format version "
            << attr<std::int64_t>(f, "format_version") << ", written by gavel "
            << attr<std::string>(f, "gavel_version") << " (" << attr<std::string>(f, "git_commit")
            << ") on " << attr<std::string>(f, "created") << "\n";
  std::cout << "  preset " << attr<std::string>(f, "preset") << ", seed "
            << attr<std::int64_t>(f, "seed") << ", backend " << attr<std::string>(f, "backend")
            << "\n";
  if (f.isGroup("sample")) {
    auto s = f.openGroup("sample");
    std::cout << "  sample: N " << attr<std::int64_t>(s, "N") << ", porosity0 "
              << attr<double>(s, "porosity0") << ", mu_comp "
              << attr<double>(s, "friction_compaction") << ", box " << attr<double>(s, "width0")
              << " x " << attr<double>(s, "height0") << " m, <m> " << attr<double>(s, "mean_mass")
              << " kg, dt " << attr<double>(s, "timestep") << " s\n";
    std::cout << "  loading: sigma_x " << attr<double>(s, "confining_stress")
              << " N/m, strain rate " << attr<double>(s, "strain_rate")
              << " /s, S = " << attr<double>(s, "rate_parameter_S") << ", Z0 "
              << attr<double>(s, "coordination0") << "\n";
    if (s.hasAttribute("warning"))
      std::cout << "  warning: " << s.readAttribute<std::string>("warning") << "\n";
  } else {
    std::cout << "  sample: not prepared yet\n";
  }
  std::cout << "  timeseries: " << rows(f, "timeseries", "step")
            << " rows; catalog: " << rows(f, "catalog", "index") << " avalanches; traces: "
            << (f.isGroup("traces") ? f.openGroup("traces").members().size() : 0) << "; snapshots: "
            << (f.isGroup("snapshots") ? f.openGroup("snapshots").members().size() : 0) << "\n";
  std::cout << "  summary: steps " << attr<std::int64_t>(f, "steps") << ", final eps_y "
            << attr<double>(f, "final_strain_y") << ", finished "
            << attr<std::int64_t>(f, "finished") << ", energy residual / work "
            << attr<double>(f, "energy_residual_relative") << " (max "
            << attr<double>(f, "energy_residual_max_relative") << "), servo error max "
            << attr<double>(f, "servo_error_max") << " rms " << attr<double>(f, "servo_error_rms")
            << "\n";
  if (f.isGroup("checkpoint") && f.openGroup("checkpoint").hasAttribute("current")) {
    // "resume with" only for a checkpoint that `gavel run --resume` accepts
    try {
      const Config config =
          Config::fromToml(f.openDataset("config/toml").readString(), path + ":/config/toml");
      std::vector<std::string> skipped;
      const Checkpoint c = readValidCheckpoint(f, path, config, &skipped);
      for (auto const& line : skipped) std::cout << "  warning: " << line << "\n";
      std::cout << "  checkpoint: " << c.slot << " at step " << c.system.control.step
                << " (resume with: gavel run --resume " << path << ")\n";
    } catch (Error const& e) {
      std::cout << "  checkpoint: not resumable: " << e.what() << "\n";
    }
  } else {
    std::cout << "  checkpoint: none (the run was stopped before its first checkpoint)\n";
  }
  if (f.hasAttribute("energy_residual_bound_exceeded") &&
      f.readAttribute<std::int64_t>("energy_residual_bound_exceeded") != 0)
    std::cout << "  warning: the energy residual left its bound of "
              << attr<double>(f, "energy_residual_bound")
              << " of the input work (max |R| / max |W| = "
              << attr<double>(f, "energy_residual_max_relative")
              << "): the energy balance does not close (docs/runs.md)\n";
  if (f.isGroup("analysis")) std::cout << "  analysis: stored (/analysis)\n";
}

void exportReducedRun(std::string const& path, std::string const& out, std::int64_t timeseries_rows,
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
    for (char const* group : {"config", "sample"})
      if (f.exists(group)) o.copyMember(f, group);
    // the columns of /catalog and /timeseries as fixed datasets of exactly their rows (the run
    // file's are extendible, in chunks of thousands of rows); /timeseries every stride-th row
    const auto columns = [&](char const* group, std::int64_t stride) {
      const auto from = f.openGroup(group);
      auto to = o.createGroup(group);
      to.copyAttributesFrom(from);
      for (auto const& name : from.members())
        if (from.isDataset(name) && from.openDataset(name).shape().size() == 1)
          to.writeEveryNth(from.openDataset(name), name, static_cast<hsize_t>(stride));
    };
    if (f.isGroup("catalog")) columns("catalog", 1);
    std::int64_t stride = 0;
    if (f.isGroup("timeseries")) {
      const auto from = f.openGroup("timeseries");
      std::int64_t longest = 0;
      for (auto const& name : from.members())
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
        "fixed datasets); every reduced_timeseries_stride-th row of /timeseries; no "
        "checkpoint, traces or snapshots");
    o.flush();
  }
  std::filesystem::rename(partial, out);
}

void exportRun(std::string const& path, std::string const& format, std::string const& from,
               std::string const& out, bool overwrite) {
  if (format != "lammps-data" && format != "xyz")
    throw Error("gavel export: --format must be lammps-data, xyz or catalog, got '" + format + "'");
  checkExportTarget(path, out, overwrite);
  FileLock lock;
  auto f = openRun(path, "gavel export", lock);
  std::vector<double> x, y, vx, vy, omega, radius, mass;
  std::vector<std::int64_t> id;
  double walls[4] = {0, 0, 0, 0};
  bool walls_measured = true;
  std::string origin;
  if (from == "checkpoint") {
    const SystemState s = readCheckpointState(f, path);
    const auto& p = s.particles;
    x = p.x;
    y = p.y;
    vx = p.vx;
    vy = p.vy;
    omega = p.omega;
    radius = p.radius;
    mass = p.mass;
    id.assign(p.id.begin(), p.id.end());
    for (int k = 0; k < 4; ++k) walls[k] = s.control.kinematics.wall_position[k];
    origin = "checkpoint at step " + std::to_string(s.control.step);
  } else if (from == "sample" || from.rfind("snapshot:", 0) == 0) {
    const bool sample = from == "sample";
    const std::string group = sample ? "sample" : "snapshots/" + from.substr(9);
    if (!f.isGroup(group)) throw Error("gavel export: " + path + " has no /" + group);
    auto g = f.openGroup(group);
    radius = g.openDataset("radius").read<double>();
    const auto pos = g.openDataset(sample ? "position0" : "position").read<double>();
    const std::size_t n = radius.size();
    x.resize(n);
    y.resize(n);
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = pos[2 * i];
      y[i] = pos[2 * i + 1];
      id[i] = static_cast<std::int64_t>(i);
    }
    if (!sample) {
      const auto vel = g.openDataset("velocity").read<double>();
      vx.resize(n);
      vy.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] = vel[2 * i];
        vy[i] = vel[2 * i + 1];
      }
      omega = g.openDataset("angular_velocity").read<double>();
    } else {
      vx.assign(n, 0.0);
      vy.assign(n, 0.0);
      omega.assign(n, 0.0);
    }
    const auto s = f.openGroup("sample");
    const double mm = s.readAttribute<double>("mean_mass");
    double r2 = 0;
    for (double r : radius) r2 += r * r;
    mass.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      mass[i] = mm * n * radius[i] * radius[i] / r2; // same density
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      lo_x = std::min(lo_x, x[i] - radius[i]);
      hi_x = std::max(hi_x, x[i] + radius[i]);
      lo_y = std::min(lo_y, y[i] - radius[i]);
      hi_y = std::max(hi_y, y[i] + radius[i]);
    }
    walls[0] = lo_x;
    walls[1] = hi_x;
    walls[2] = lo_y;
    walls[3] = hi_y;
    walls_measured = g.hasAttribute("wall_left"); // run files since the export's input deck
    if (walls_measured) {
      walls[0] = g.readAttribute<double>("wall_left");
      walls[1] = g.readAttribute<double>("wall_right");
      walls[2] = g.readAttribute<double>("wall_bottom");
      walls[3] = g.readAttribute<double>("wall_top");
    }
    origin = sample ? "sample after preparation" : "snapshot " + from.substr(9);
  } else {
    throw Error("gavel export: --from must be checkpoint, sample or snapshot:K, got '" + from +
                "'");
  }
  const std::size_t count = radius.size();
  for (std::size_t i = 0; i < count; ++i) {
    const double values[] = {x[i], y[i], vx[i], vy[i], omega[i], radius[i], mass[i]};
    for (double v : values)
      if (!std::isfinite(v))
        throw Error("gavel export: particle " + std::to_string(id[i]) + " of " + path + " (" +
                    origin + ") has a non-finite position, velocity, radius or mass (" +
                    std::to_string(v) + "); nothing was written");
  }
  for (double w : walls)
    if (!std::isfinite(w))
      throw Error("gavel export: the walls of " + path + " (" + origin +
                  ") are not finite; nothing was written");
  // in global-ID order (a checkpoint holds memory order)
  std::vector<std::size_t> order(id.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  ExportedState state;
  for (std::size_t i : order) {
    state.x.push_back(x[i]);
    state.y.push_back(y[i]);
    state.vx.push_back(vx[i]);
    state.vy.push_back(vy[i]);
    state.omega.push_back(omega[i]);
    state.radius.push_back(radius[i]);
    state.mass.push_back(mass[i]);
    state.id.push_back(id[i]);
  }
  for (int k = 0; k < 4; ++k) state.walls[k] = walls[k];
  state.walls_measured = walls_measured;
  state.source = path + " (" + origin + ")";
  if (format == "lammps-data")
    writeLammps(state, exportedContactLaw(f, from), out);
  else
    writeXyz(state, out);
}

} // namespace host
} // namespace gavel
