/// \file Export.cpp
/// `gavel export` of states: one state (the prepared sample, a checkpoint, a snapshot) or every
/// snapshot, read into an ExportedState (ID order, contacts with F_n = k_n delta) and written
/// as a LAMMPS data file and deck, extended XYZ, a LAMMPS dump or VTU.
#include "app/Inspect.hpp"
#include "app/RunFileAccess.hpp"
#include "core/Error.hpp"
#include "core/FileLock.hpp"
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"
#include "host/config/Config.hpp"
#include "host/run/RunFile.hpp"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace gavel::app {

// the host types that the exports read from a run file's checkpoint
using host::Config;
using host::ContactList;
using host::readCheckpointState;
using host::SystemState;

using detail::checkExportTarget;
using detail::openRun;

namespace {

/// The disk-disk contacts of an exported state, in (lower ID, higher ID) order.
struct ExportedContacts {
  std::vector<std::size_t> a, b;    ///< rows of the two disks in ExportedState (a < b)
  std::vector<double> overlap;      ///< delta = r_a + r_b - |x_b - x_a| > 0 [m]
  std::vector<double> normal_force; ///< F_n = k_n delta [N]
  /// The stored tangential spring F_t on disk a along t = z x n [N]; empty when the state
  /// holds no contact history (contacts found from the positions, see `stored`)
  std::vector<double> tangential_force;
  /// true: the state's own contact list (a snapshot's, or the checkpoint's neighbour rows);
  /// false: every pair with delta > 0 found from positions and radii (/sample, and snapshots of
  /// run files written before snapshots held contacts)
  bool stored = false;
  double normal_stiffness = 0; ///< k_n of /config [N/m]
};

/// What `gavel export` writes, sorted by global ID.
struct ExportedState {
  std::vector<double> x, y, vx, vy, omega, radius, mass; ///< [m], [m/s], [rad/s], [m], [kg]
  std::vector<std::int64_t> id;                          ///< gavel's global IDs (0-based)
  std::vector<std::int64_t> contact_count;               ///< disk-disk contacts per disk
  ExportedContacts contacts;
  double walls[4] = {0, 0, 0, 0}; ///< left, right, bottom, top [m]
  bool walls_measured = true;     ///< false: the disks' bounding box stands in for the walls
  std::int64_t step = 0;          ///< loading step of the state (0: the prepared sample)
  double strain_y = std::numeric_limits<double>::quiet_NaN(); ///< eps_y [1]; NaN: not stored
  std::string source;                                         ///< file and state, for the headers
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

ExportedLaw exportedContactLaw(const hdf5::File& f, const std::string& from) {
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
void writeLammps(const ExportedState& s, const ExportedLaw& law, const std::string& out) {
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

/// One per-disk quantity of the trajectory formats (extended XYZ, LAMMPS dump, VTU point data):
/// its name in each format (nullptr: not in that format) and its values, space-separated. This
/// table is the one place that maps the exported state to the formats' columns.
struct DiskColumn {
  const char* xyz;  ///< extended XYZ Properties entry (name:type:components)
  const char* dump; ///< LAMMPS dump ATOMS keywords, one per component
  const char* vtu;  ///< VTU PointData array name (nullptr: the points themselves, or none)
  const char* vtu_type;
  int components;
  void (*write)(std::ostream&, const ExportedState&, std::size_t row);
};

constexpr DiskColumn kDiskColumns[] = {
    {"id:I:1", "id", "id", "Int64", 1,
     [](std::ostream& o, const ExportedState& s, std::size_t i) { o << exportedId(s.id[i]); }},
    {nullptr, "type", nullptr, "Int64", 1,
     [](std::ostream& o, const ExportedState&, std::size_t) { o << 1; }},
    {"pos:R:3", "x y z", nullptr, "Float64", 3,
     [](std::ostream& o, const ExportedState& s, std::size_t i) {
       o << s.x[i] << " " << s.y[i] << " 0";
     }},
    {"radius:R:1", "radius", "radius", "Float64", 1,
     [](std::ostream& o, const ExportedState& s, std::size_t i) { o << s.radius[i]; }},
    {"velo:R:3", "vx vy vz", "velocity", "Float64", 3,
     [](std::ostream& o, const ExportedState& s, std::size_t i) {
       o << s.vx[i] << " " << s.vy[i] << " 0";
     }},
    {"omega:R:1", "omegaz", "angular_velocity", "Float64", 1,
     [](std::ostream& o, const ExportedState& s, std::size_t i) { o << s.omega[i]; }},
    {"contacts:I:1", "contacts", "contacts", "Int64", 1,
     [](std::ostream& o, const ExportedState& s, std::size_t i) { o << s.contact_count[i]; }},
};

/// The row of one disk in a trajectory format: the columns that have a name there.
void writeDiskRow(std::ostream& o, const ExportedState& s, std::size_t i,
                  const char* DiskColumn::*name) {
  bool first = true;
  for (const auto& column : kDiskColumns) {
    if (column.*name == nullptr) continue;
    if (!first) o << " ";
    column.write(o, s, i);
    first = false;
  }
  o << "\n";
}

/// One frame of extended XYZ (OVITO): the box of the walls, IDs as in the LAMMPS export, and
/// the step and eps_y as frame attributes.
void writeXyzFrame(std::ostream& o, const ExportedState& s) {
  const std::size_t n = s.radius.size();
  o << n << "\n"
    << "Lattice=\"" << s.walls[1] - s.walls[0] << " 0 0 0 " << s.walls[3] - s.walls[2]
    << " 0 0 0 0.002\" Origin=\"" << s.walls[0] << " " << s.walls[2] << " -0.001\" Properties=";
  bool first = true;
  for (const auto& column : kDiskColumns) {
    if (column.xyz == nullptr) continue;
    o << (first ? "" : ":") << column.xyz;
    first = false;
  }
  o << " pbc=\"F F F\" Timestep=" << s.step;
  if (!std::isnan(s.strain_y)) o << " strain_y=" << s.strain_y;
  o << " Comment=\"gavel " << s.source << "; id = gavel global ID + 1\"\n";
  for (std::size_t i = 0; i < n; ++i) writeDiskRow(o, s, i, &DiskColumn::xyz);
}

/// One frame of a LAMMPS text dump (dump custom): the loading step as TIMESTEP, the walls as a
/// fixed box, the disks in ID order.
void writeDumpFrame(std::ostream& o, const ExportedState& s) {
  o << "ITEM: TIMESTEP\n"
    << s.step << "\nITEM: NUMBER OF ATOMS\n"
    << s.radius.size() << "\nITEM: BOX BOUNDS ff ff pp\n"
    << s.walls[0] << " " << s.walls[1] << "\n"
    << s.walls[2] << " " << s.walls[3] << "\n"
    << "-0.5 0.5\nITEM: ATOMS";
  for (const auto& column : kDiskColumns)
    if (column.dump != nullptr) o << " " << column.dump;
  o << "\n";
  for (std::size_t i = 0; i < s.radius.size(); ++i) writeDiskRow(o, s, i, &DiskColumn::dump);
}

/// A text file written whole, or an error naming it.
template <class Body>
void writeText(const std::string& out, Body&& body) {
  std::ofstream o(out);
  if (!o) throw Error("gavel export: cannot write " + out);
  o << std::setprecision(17);
  body(o);
  if (!o.flush()) throw Error("gavel export: writing " + out + " failed");
}

/// Text for an XML comment, which may not hold "--".
std::string xmlCommentText(std::string text) {
  for (std::size_t at = text.find("--"); at != std::string::npos; at = text.find("--", at))
    text.replace(at, 2, "- -");
  return text;
}

/// VTK XML unstructured grid (ParaView), ASCII: the disk centres as points with the point data
/// of kDiskColumns, and the contacts as line cells (VTK_LINE = 3) between the two centres
/// with their normal force, overlap and (when stored) tangential force as cell data.
void writeVtu(std::ostream& o, const ExportedState& s) {
  const std::size_t n = s.radius.size();
  const auto& c = s.contacts;
  const std::size_t m = c.a.size();
  const auto array = [&o](const char* type, const char* name, int components, auto&& values) {
    o << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
      << components << "\" format=\"ascii\">\n";
    values();
    o << "        </DataArray>\n";
  };
  const auto doubles = [&o](const std::vector<double>& v) {
    for (double x : v) o << x << "\n";
  };
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- gavel " << xmlCommentText(s.source)
    << ". Points: disk centres [m] in ID order (id = gavel global ID "
    << "+ 1). Cells: disk-disk contacts as lines, normal_force = k_n overlap with k_n = "
    << c.normal_stiffness << " N/m, "
    << (c.stored ? "from the contact list stored with the state (tangential_force: the stored "
                   "tangential spring on the lower-ID disk along t = z x n [N])"
                 : "found from positions and radii (overlap > 0): the state stores no contacts, "
                   "so there is no tangential force")
    << ". SI units, disks of unit thickness. -->\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n"
    << "  <UnstructuredGrid>\n    <FieldData>\n";
  array("Int64", "step", 1, [&] { o << s.step << "\n"; });
  if (!std::isnan(s.strain_y)) array("Float64", "strain_y", 1, [&] { o << s.strain_y << "\n"; });
  array("Float64", "walls", 4, [&] {
    o << s.walls[0] << " " << s.walls[1] << " " << s.walls[2] << " " << s.walls[3] << "\n";
  });
  o << "    </FieldData>\n"
    << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << m << "\">\n"
    << "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  for (const auto& column : kDiskColumns) {
    if (column.vtu == nullptr) continue;
    array(column.vtu_type, column.vtu, column.components, [&] {
      for (std::size_t i = 0; i < n; ++i) {
        column.write(o, s, i);
        o << "\n";
      }
    });
  }
  o << "      </PointData>\n      <CellData Scalars=\"normal_force\">\n";
  array("Float64", "normal_force", 1, [&] { doubles(c.normal_force); });
  if (c.stored) array("Float64", "tangential_force", 1, [&] { doubles(c.tangential_force); });
  array("Float64", "overlap", 1, [&] { doubles(c.overlap); });
  o << "      </CellData>\n      <Points>\n";
  array("Float64", "position", 3, [&] {
    for (std::size_t i = 0; i < n; ++i) o << s.x[i] << " " << s.y[i] << " 0\n";
  });
  o << "      </Points>\n      <Cells>\n";
  array("Int64", "connectivity", 1, [&] {
    for (std::size_t k = 0; k < m; ++k) o << c.a[k] << " " << c.b[k] << "\n";
  });
  array("Int64", "offsets", 1, [&] {
    for (std::size_t k = 0; k < m; ++k) o << 2 * (k + 1) << "\n";
  });
  array("UInt8", "types", 1, [&] {
    for (std::size_t k = 0; k < m; ++k) o << "3\n";
  });
  o << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

/// A ParaView collection (.pvd) of VTU frames, each at its eps_y (or step) as the time value.
void writePvd(std::ostream& o, const std::vector<ExportedState>& frames,
              const std::vector<std::string>& files) {
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- gavel snapshots; timestep = eps_y of each snapshot -->\n"
    << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "  <Collection>\n";
  for (std::size_t k = 0; k < frames.size(); ++k)
    o << "    <DataSet timestep=\""
      << (std::isnan(frames[k].strain_y) ? static_cast<double>(frames[k].step) : frames[k].strain_y)
      << "\" group=\"\" part=\"0\" file=\"" << std::filesystem::path(files[k]).filename().string()
      << "\"/>\n";
  o << "  </Collection>\n</VTKFile>\n";
}

} // namespace

std::string lammpsDeckPath(const std::string& data_file) {
  std::filesystem::path p(data_file);
  if (p.extension() == ".data") return p.replace_extension(".in").string();
  return data_file + ".in";
}

namespace {

/// The rows (ID order) of the two disks of each contact given by global IDs, with F_n = k_n
/// delta; sorted by (a, b). Throws for an ID outside the state or a non-finite value.
void setContacts(ExportedState& s, const std::vector<std::int64_t>& pairs,
                 const std::vector<double>& overlap, const std::vector<double>& tangential,
                 const std::string& what) {
  const std::size_t n = s.id.size();
  std::vector<std::size_t> row_of(n, n);
  for (std::size_t i = 0; i < n; ++i)
    if (s.id[i] >= 0 && static_cast<std::size_t>(s.id[i]) < n)
      row_of[static_cast<std::size_t>(s.id[i])] = i;
  const std::size_t m = overlap.size();
  if (pairs.size() != 2 * m || (!tangential.empty() && tangential.size() != m))
    throw Error("gavel export: " + what + ": " + std::to_string(pairs.size() / 2) +
                " contact pairs but " + std::to_string(m) + " overlaps and " +
                std::to_string(tangential.size()) + " tangential forces");
  std::vector<std::size_t> order(m);
  std::vector<std::size_t> a(m), b(m);
  for (std::size_t k = 0; k < m; ++k) {
    for (const std::int64_t id : {pairs[2 * k], pairs[2 * k + 1]})
      if (id < 0 || static_cast<std::size_t>(id) >= n || row_of[static_cast<std::size_t>(id)] == n)
        throw Error("gavel export: " + what + ": contact " + std::to_string(k) + " names disk ID " +
                    std::to_string(id) + ", expected an ID in [0, " + std::to_string(n) + ")");
    a[k] = row_of[static_cast<std::size_t>(pairs[2 * k])];
    b[k] = row_of[static_cast<std::size_t>(pairs[2 * k + 1])];
    if (a[k] > b[k]) std::swap(a[k], b[k]);
    if (!std::isfinite(overlap[k]) || (!tangential.empty() && !std::isfinite(tangential[k])))
      throw Error("gavel export: " + what + ": contact " + std::to_string(k) +
                  " has a non-finite overlap or tangential force; nothing was written");
    order[k] = k;
  }
  std::sort(order.begin(), order.end(),
            [&](std::size_t p, std::size_t q) { return a[p] != a[q] ? a[p] < a[q] : b[p] < b[q]; });
  auto& c = s.contacts;
  for (std::size_t k : order) {
    c.a.push_back(a[k]);
    c.b.push_back(b[k]);
    c.overlap.push_back(overlap[k]);
    c.normal_force.push_back(c.normal_stiffness * overlap[k]);
    if (!tangential.empty()) c.tangential_force.push_back(tangential[k]);
  }
  s.contact_count.assign(n, 0);
  for (std::size_t k = 0; k < c.a.size(); ++k) {
    s.contact_count[c.a[k]] += 1;
    s.contact_count[c.b[k]] += 1;
  }
}

/// Every pair of disks that overlaps (delta = r_a + r_b - |x_b - x_a| > 0), for states that
/// store no contacts: a sweep along x over the disks sorted by x, each disk against those
/// within r_a + r_max of it.
void findContacts(ExportedState& s, const std::string& what) {
  const std::size_t n = s.radius.size();
  double r_max = 0;
  for (double r : s.radius) r_max = std::max(r_max, r);
  std::vector<std::size_t> by_x(n);
  for (std::size_t i = 0; i < n; ++i) by_x[i] = i;
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t p, std::size_t q) {
    return s.x[p] != s.x[q] ? s.x[p] < s.x[q] : p < q;
  });
  std::vector<std::int64_t> pairs;
  std::vector<double> overlap;
  for (std::size_t u = 0; u < n; ++u) {
    const std::size_t i = by_x[u];
    for (std::size_t v = u + 1; v < n && s.x[by_x[v]] - s.x[i] < s.radius[i] + r_max; ++v) {
      const std::size_t j = by_x[v];
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
      const double delta = s.radius[i] + s.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (delta <= 0) continue;
      pairs.push_back(std::min(s.id[i], s.id[j]));
      pairs.push_back(std::max(s.id[i], s.id[j]));
      overlap.push_back(delta);
    }
  }
  s.contacts.stored = false;
  setContacts(s, pairs, overlap, {}, what);
}

/// The state named by `from` ("checkpoint", "sample" or "snapshot:K"), sorted by global ID,
/// with its contacts; every value checked finite.
ExportedState readState(const hdf5::File& f, const std::string& path, const std::string& from) {
  std::vector<double> x, y, vx, vy, omega, radius, mass;
  std::vector<std::int64_t> id;
  double walls[4] = {0, 0, 0, 0};
  bool walls_measured = true;
  std::string origin;
  std::int64_t step = 0;
  double strain_y = std::numeric_limits<double>::quiet_NaN();
  // the contacts by global ID, when the state stores them
  bool contacts_stored = false;
  std::vector<std::int64_t> pairs;
  std::vector<double> overlap, tangential;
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
    step = s.control.step;
    origin = "checkpoint at step " + std::to_string(s.control.step);
    const ContactList c = touchingPairs(p, s);
    contacts_stored = true;
    pairs = c.pairs;
    overlap = c.overlap;
    tangential = c.tangential_force;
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
      if (g.hasAttribute("step")) step = g.readAttribute<std::int64_t>("step");
      if (g.hasAttribute("strain_y")) strain_y = g.readAttribute<double>("strain_y");
      contacts_stored = g.isDataset("contacts") && g.isDataset("contact_overlap") &&
                        g.isDataset("contact_tangential_force");
      if (contacts_stored) {
        pairs = g.openDataset("contacts").read<std::int64_t>();
        overlap = g.openDataset("contact_overlap").read<double>();
        tangential = g.openDataset("contact_tangential_force").read<double>();
      }
    } else {
      vx.assign(n, 0.0);
      vy.assign(n, 0.0);
      omega.assign(n, 0.0);
      strain_y = 0.0;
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
  if (x.size() != count || y.size() != count || vx.size() != count || vy.size() != count ||
      omega.size() != count)
    throw Error("gavel export: " + path + " (" + origin +
                ") holds datasets of different lengths (radius: " + std::to_string(count) +
                " disks); nothing was written");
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
  state.step = step;
  state.strain_y = strain_y;
  state.source = path + " (" + origin + ")";
  const Config config =
      Config::fromToml(f.openDataset("config/toml").readString(), path + ":/config/toml");
  state.contacts.normal_stiffness = config.contact.normal_stiffness;
  state.contacts.stored = contacts_stored;
  const std::string what = path + " (" + origin + ")";
  if (contacts_stored)
    setContacts(state, pairs, overlap, tangential, what);
  else
    findContacts(state, what);
  return state;
}

/// The snapshot names of a run file (/snapshots/<k>), by k.
std::vector<std::string> snapshotNames(const hdf5::File& f, const std::string& path) {
  std::vector<std::string> names;
  if (f.isGroup("snapshots")) names = f.openGroup("snapshots").members();
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  if (names.empty())
    throw Error("gavel export --all-snapshots: " + path +
                " holds no snapshots (/snapshots is empty; a run takes them at the strains of "
                "output.snapshot_intervals or output.snapshot_strains)");
  return names;
}

void writeState(const ExportedState& state, const std::string& format, const std::string& out,
                const hdf5::File& f, const std::string& from) {
  if (format == "lammps-data")
    writeLammps(state, exportedContactLaw(f, from), out);
  else if (format == "xyz")
    writeText(out, [&](std::ostream& o) { writeXyzFrame(o, state); });
  else if (format == "lammps-dump")
    writeText(out, [&](std::ostream& o) { writeDumpFrame(o, state); });
  else
    writeText(out, [&](std::ostream& o) { writeVtu(o, state); });
}

void checkFormat(const std::string& format) {
  if (format != "lammps-data" && format != "lammps-dump" && format != "xyz" && format != "vtu")
    throw Error("gavel export: --format must be lammps-data, lammps-dump, xyz, vtu or catalog, "
                "got '" +
                format + "'");
}

} // namespace

void exportRun(const std::string& path, const std::string& format, const std::string& from,
               const std::string& out, bool overwrite) {
  checkFormat(format);
  checkExportTarget(path, out, overwrite);
  FileLock lock;
  auto f = openRun(path, "gavel export", lock);
  writeState(readState(f, path, from), format, out, f, from);
}

std::string snapshotFramePath(const std::string& pvd, std::size_t k) {
  std::filesystem::path p(pvd);
  if (p.extension() == ".pvd") p.replace_extension();
  char index[32];
  std::snprintf(index, sizeof index, "-%04zu.vtu", k);
  return p.string() + index;
}

std::vector<std::string> exportSnapshots(const std::string& path,
                                         const std::vector<SnapshotExport>& outputs,
                                         bool overwrite) {
  for (const auto& o : outputs) {
    if (o.format == "lammps-data" || o.format == "catalog")
      throw Error("gavel export --all-snapshots: --format " + o.format +
                  " holds one state; for all snapshots use xyz, lammps-dump or vtu");
    checkFormat(o.format);
  }
  FileLock lock;
  auto f = openRun(path, "gavel export", lock);
  const auto names = snapshotNames(f, path);
  // every output checked before any is written
  std::vector<std::string> written;
  for (const auto& o : outputs) {
    written.push_back(o.out);
    if (o.format == "vtu")
      for (const auto& name : names) written.push_back(snapshotFramePath(o.out, std::stoul(name)));
  }
  for (std::size_t i = 0; i < written.size(); ++i) {
    checkExportTarget(path, written[i], overwrite);
    for (std::size_t j = 0; j < i; ++j)
      if (written[i] == written[j])
        throw Error("gavel export --all-snapshots: two outputs are both " + written[i]);
  }
  std::vector<ExportedState> frames;
  for (const auto& name : names) frames.push_back(readState(f, path, "snapshot:" + name));
  for (const auto& o : outputs) {
    if (o.format == "xyz") {
      writeText(o.out, [&](std::ostream& s) {
        for (auto const& frame : frames) writeXyzFrame(s, frame);
      });
    } else if (o.format == "lammps-dump") {
      writeText(o.out, [&](std::ostream& s) {
        for (auto const& frame : frames) writeDumpFrame(s, frame);
      });
    } else {
      std::vector<std::string> files;
      for (std::size_t k = 0; k < frames.size(); ++k) {
        files.push_back(snapshotFramePath(o.out, std::stoul(names[k])));
        writeText(files.back(), [&](std::ostream& s) { writeVtu(s, frames[k]); });
      }
      writeText(o.out, [&](std::ostream& s) { writePvd(s, frames, files); });
    }
  }
  return written;
}

} // namespace gavel::app
