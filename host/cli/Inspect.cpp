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
  std::ofstream o(out);
  if (!o) throw Error("gavel export: cannot write " + out);
  o << std::setprecision(17);
  const std::size_t n = radius.size();
  if (format == "lammps-data") {
    // atom_style sphere in 2D: the density column is mass per area (LAMMPS read_data for
    // dimension 2), so that LAMMPS' mass equals gavel's m = rho pi r^2 per unit thickness
    o << "LAMMPS data file written by gavel from " << path << " (" << origin
      << "), SI units, 2D\n\n"
      << n << " atoms\n1 atom types\n\n"
      << walls[0] << " " << walls[1] << " xlo xhi\n"
      << walls[2] << " " << walls[3] << " ylo yhi\n"
      << "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < n; ++i)
      o << id[i] + 1 << " 1 " << 2 * radius[i] << " "
        << mass[i] / (3.14159265358979323846 * radius[i] * radius[i]) << " " << x[i] << " " << y[i]
        << " 0\n";
    o << "\nVelocities\n\n";
    for (std::size_t i = 0; i < n; ++i)
      o << id[i] + 1 << " " << vx[i] << " " << vy[i] << " 0 0 0 " << omega[i] << "\n";
  } else {
    o << n << "\n"
      << "Lattice=\"" << walls[1] - walls[0] << " 0 0 0 " << walls[3] - walls[2]
      << " 0 0 0 0.002\" Origin=\"" << walls[0] << " " << walls[2]
      << " -0.001\" Properties=id:I:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1"
      << " pbc=\"F F F\" Comment=\"gavel " << path << " " << origin << "\"\n";
    for (std::size_t i = 0; i < n; ++i)
      o << id[i] << " " << x[i] << " " << y[i] << " 0 " << radius[i] << " " << vx[i] << " " << vy[i]
        << " 0 " << omega[i] << "\n";
  }
  if (!o) throw Error("gavel export: writing " + out + " failed");
}

} // namespace host
} // namespace gavel
