#pragma once
/// \file Packing.hpp
/// Dense confined packings of any size for the step benchmark: one jammed tile (prepareTile),
/// cached on disk outside the clone and copied side by side. Particles on a tile's
/// boundary touch its wall within ~1e-7 m, so neighbouring copies meet with overlaps of that
/// order: a packing with ~4 contacts per disk everywhere, seams included.
#include "core/Error.hpp"
#include "host/DiskPlacement.hpp"
#include "host/System.hpp"
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace gavel::bench {

struct Packing {
  host::HostParticles particles;  ///< zero velocities
  double walls[4] = {0, 0, 0, 0}; ///< x_l, x_r, y_b, y_t [m]
  double dt = 0.0;                ///< timestep of the tile's preparation [s]
  int tile_size = 0;              ///< particles per tile
  int tiles_x = 1, tiles_y = 1;   ///< copies along x and y
};

/// $GAVEL_CACHE/bench, else $XDG_CACHE_HOME/gavel/bench, else ~/.cache/gavel/bench.
inline std::string defaultCacheDirectory() {
  if (const char* c = std::getenv("GAVEL_CACHE"); c && *c) return std::string(c) + "/bench";
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::string(x) + "/gavel/bench";
  const char* home = std::getenv("HOME");
  return std::string(home ? home : ".") + "/.cache/gavel/bench";
}

namespace detail {
constexpr char kTileMagic[8] = {'G', 'V', 'L', 'T', 'I', 'L', 'E', '1'};

template <class T>
void writeVector(std::ofstream& out, const std::vector<T>& v) {
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void readVector(std::ifstream& in, std::vector<T>& v, std::size_t n) {
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
} // namespace detail

struct PreparationOptions {
  double sigma = 1.0e5;     ///< target wall stress [N/m]
  double friction = 0.5;    ///< mu of the final equilibration [1]
  double damping = 0.7;     ///< local damping during the preparation (overrides alpha = 0.05) [1]
  double density = 1.96e15; ///< rho, as the kernel tests: <m> = 6.25 k_n s^2 [kg/m^3]
  double stiffness = 1.0e9; ///< k_n = k_t [N/m]; the tile's walls have twice this (see above)
  long max_steps = 2000000; ///< give up beyond this [1]
};

/// A jammed tile (docs/method.md sections 5.3-5.5 with the preparation overrides above): random
/// sequential placement of radii r/1.5 (r uniform in [0.8, 1.2] mm) in a box of aspect 1:2 sized
/// for packing fraction 0.84; frictionless inflation with fixed walls by YADE's rule (every 10
/// steps r *= 1 + (sigma - sigma_mean)/sigma * 2 sigma/k_n) until the mean wall stress first
/// reaches sigma; positions, radii and walls scaled so that <r> = 1 mm (stress-invariant);
/// frictionless servo walls until the unbalanced-force ratio is below 2e-3 (at least 20000, at most
/// 150000 steps: 5000 disks were still at R_u ~ 1.4e-2 after 2.2e5 steps); then friction `friction`
/// and servo walls until every wall is within 1 % of sigma, the unbalanced-force ratio is below
/// 1e-4 and E_K/U below 1e-5 (checked every 2000 steps). Frictionless disks alone creep for a long
/// time near jamming (tried: 2e5 steps for 1000 disks without settling); the final friction arrests
/// them. The tile's walls have stiffness 2 k_n: a disk touching a wall with overlap delta then
/// carries 2 k_n delta, exactly what it carries against its mirror image (overlap 2 delta,
/// stiffness k_n) when tilePacking mirrors the copies across the seams.
inline Packing prepareTile(int n, std::uint64_t seed, const PreparationOptions& o, bool verbose) {
  using Space = Kokkos::DefaultHostExecutionSpace;
  constexpr double pi = 3.14159265358979323846;
  const double lambda0 = 1.5;
  const double mean_r2 = (1.2e-3 * 1.2e-3 * 1.2e-3 - 0.8e-3 * 0.8e-3 * 0.8e-3) / (3.0 * 0.4e-3);
  const double w = std::sqrt(n * pi * mean_r2 / 0.84 / 2.0);
  const auto initial =
      host::randomDisks(n, w, 2.0 * w, 0.8e-3 / lambda0, 1.2e-3 / lambda0, o.density, seed);
  host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = o.stiffness;
  params.contact.wall_stiffness = 2.0 * o.stiffness; // mirrored seams balance exactly
  params.contact.friction = 0.0;
  params.damping.translational = params.damping.rotational = o.damping;
  host::System<Space> s(Space(), params, initial);
  s.setWalls(-0.5 * w, 0.5 * w, -w, w);
  double m_min = 1e300;
  for (double m : initial.mass) m_min = std::min(m_min, m);
  double scale = 1.0; // radius factor so far
  auto setTimestep = [&]() {
    s.setTimestep(0.8 * std::sqrt(m_min * scale * scale / (12.0 * o.stiffness)));
  };
  setTimestep();
  auto& c = s.control();
  auto wallStress = [&](int k) {
    const auto& p = c.kinematics.wall_position;
    const double length = (k == kernels::kLeft || k == kernels::kRight)
                              ? p[kernels::kTop] - p[kernels::kBottom]
                              : p[kernels::kRight] - p[kernels::kLeft];
    return c.wall_force[k] / length;
  };
  auto meanStress = [&]() {
    return 0.25 * (wallStress(0) + wallStress(1) + wallStress(2) + wallStress(3));
  };
  long step = 0;
  auto report = [&](const char* phase) {
    if (!verbose) return;
    const auto ob = s.observe();
    std::printf(
        "#   %-10s step %8ld  phi %.4f  sigma %.3e %.3e %.3e %.3e  Z %.3f  E_K/U %.2e  R_u %.2e\n",
        phase, step, 1.0 - ob.porosity, wallStress(0), wallStress(1), wallStress(2), wallStress(3),
        ob.coordination, c.energy.kinetic_energy / c.energy.elastic_energy,
        ob.unbalanced_force_ratio);
    std::fflush(stdout);
  };
  // frictionless inflation with fixed walls
  const double growth = 2.0 * o.sigma / o.stiffness;
  while (meanStress() < o.sigma) {
    if (step > o.max_steps)
      throw Error("gavel-bench: the tile did not reach the wall stress by inflation");
    s.advance(10);
    step += 10;
    const double factor = 1.0 + (o.sigma - meanStress()) / o.sigma * growth;
    if (meanStress() < o.sigma) {
      s.scaleRadii(factor);
      scale *= factor;
    }
    if (step % 100 == 0) setTimestep();
    if (step % 10000 == 0) report("inflation");
  }
  report("inflated");
  // <r> = 1 mm exactly (docs/method.md section 5.5 step 2)
  {
    const auto h = s.hostParticles();
    double r_sum = 0;
    for (double r : h.radius) r_sum += r;
    const double f = 1.0e-3 / (r_sum / n);
    s.scaleGeometry(f, f * f);
    scale *= f;
    setTimestep();
  }
  for (int k = 0; k < kernels::kWallCount; ++k) {
    c.wall_mode[k] = static_cast<int>(kernels::WallMode::Servo);
    c.wall_target_stress[k] = o.sigma;
  }
  c.servo_reference_overlap = o.sigma / o.stiffness * 2.0e-3;
  c.servo_search = 0.01;
  c.servo_cap = 1.0;
  s.pushControl();
  // frictionless servo until nearly balanced, so that the state is close to an equilibrium
  // with F_t = 0 (the benchmark starts from zero tangential history)
  for (long frictionless = 0;;) {
    if (step > o.max_steps) throw Error("gavel-bench: the frictionless tile did not settle");
    s.advance(5000);
    step += 5000;
    frictionless += 5000;
    const auto ob = s.observe();
    if (frictionless % 20000 == 0) report("servo mu=0");
    if (frictionless >= 20000 && (ob.unbalanced_force_ratio < 2e-3 || frictionless >= 150000))
      break;
  }
  report("servo mu=0");
  s.setFriction(o.friction);
  c.servo_cap = 0.1;
  s.pushControl();
  long settled = 0;
  for (;;) {
    if (step > o.max_steps)
      throw Error("gavel-bench: the tile did not settle within the step limit");
    s.advance(2000);
    step += 2000;
    settled += 2000;
    const auto ob = s.observe();
    double error = 0;
    for (int k = 0; k < kernels::kWallCount; ++k)
      error = std::max(error, std::fabs(wallStress(k) - o.sigma) / o.sigma);
    if (settled % 20000 == 0) report("servo");
    if (settled >= 10000 && error < 1e-2 && ob.unbalanced_force_ratio < 1e-4 &&
        c.energy.kinetic_energy < 1e-5 * c.energy.elastic_energy)
      break;
  }
  report("settled");
  s.zeroVelocities();
  Packing tile;
  tile.tile_size = n;
  tile.particles = s.hostParticles();
  for (int k = 0; k < kernels::kWallCount; ++k) tile.walls[k] = c.kinematics.wall_position[k];
  m_min = 1e300;
  for (double m : tile.particles.mass) m_min = std::min(m_min, m);
  // the static bound with Z = 6 of docs/method.md section 4.1
  tile.dt = 0.8 * std::sqrt(m_min / (12.0 * o.stiffness));
  auto& p = tile.particles;
  for (auto* v : {&p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque}) v->assign(n, 0.0);
  return tile;
}

/// The tile of `n` disks for `seed` (prepareTile), read from `cache_dir` when present,
/// otherwise prepared (minutes on 2 cores for 5000 disks) and stored there.
inline Packing loadOrPrepareTile(int n, std::uint64_t seed, const PreparationOptions& o,
                                 const std::string& cache_dir, bool verbose) {
  namespace fs = std::filesystem;
  char name[160];
  std::snprintf(name, sizeof name, "tile-v4-n%d-seed%llu-sigma%.3g-mu%.3g.bin", n,
                static_cast<unsigned long long>(seed), o.sigma, o.friction);
  const fs::path path = fs::path(cache_dir) / name;
  Packing tile;
  tile.tile_size = n;
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      char magic[8];
      std::int32_t stored_n = 0;
      in.read(magic, 8);
      in.read(reinterpret_cast<char*>(&stored_n), sizeof stored_n);
      in.read(reinterpret_cast<char*>(tile.walls), sizeof tile.walls);
      in.read(reinterpret_cast<char*>(&tile.dt), sizeof tile.dt);
      if (in && std::equal(magic, magic + 8, detail::kTileMagic) && stored_n == n) {
        auto& p = tile.particles;
        detail::readVector(in, p.x, n);
        detail::readVector(in, p.y, n);
        detail::readVector(in, p.radius, n);
        detail::readVector(in, p.mass, n);
        detail::readVector(in, p.inertia, n);
        detail::readVector(in, p.id, n);
        if (in) {
          for (auto* v : {&p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque}) v->assign(n, 0.0);
          if (verbose) std::printf("# tile: %s (cached)\n", path.c_str());
          return tile;
        }
      }
      if (verbose) std::printf("# tile: %s unreadable, preparing again\n", path.c_str());
    }
  }
  if (verbose) {
    std::printf("# tile: preparing %d disks (seed %llu, sigma %.3g N/m) into %s\n", n,
                static_cast<unsigned long long>(seed), o.sigma, path.c_str());
    std::fflush(stdout);
  }
  tile = prepareTile(n, seed, o, verbose);
  auto& p = tile.particles;
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  const fs::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    const std::int32_t stored_n = n;
    out.write(detail::kTileMagic, 8);
    out.write(reinterpret_cast<const char*>(&stored_n), sizeof stored_n);
    out.write(reinterpret_cast<const char*>(tile.walls), sizeof tile.walls);
    out.write(reinterpret_cast<const char*>(&tile.dt), sizeof tile.dt);
    detail::writeVector(out, p.x);
    detail::writeVector(out, p.y);
    detail::writeVector(out, p.radius);
    detail::writeVector(out, p.mass);
    detail::writeVector(out, p.inertia);
    detail::writeVector(out, p.id);
    if (!out) throw Error("gavel-bench: cannot write the tile cache " + partial.string());
  }
  fs::rename(partial, path, ec);
  if (ec) throw Error("gavel-bench: cannot rename " + partial.string() + ": " + ec.message());
  return tile;
}

/// `copies` = tiles_x * tiles_y copies of `tile` side by side (tiles_y the largest divisor
/// <= sqrt(copies)), centred on the origin; copy c holds global IDs c*n_tile + id. Every other
/// copy is mirrored across each seam, so a disk touching a tile wall meets its own mirror image
/// head-on (overlap twice its wall overlap, ~2e-7 m): shifted copies would leave the seams
/// open, since two disks tangent to a line from opposite sides rarely touch, and the tiles
/// would rearrange into each other's boundary layers. Walls around the whole.
inline Packing tilePacking(const Packing& tile, int copies) {
  if (copies < 1) throw Error("gavel-bench: at least one tile, got " + std::to_string(copies));
  int ty = 1;
  for (int d = 1; d * d <= copies; ++d)
    if (copies % d == 0) ty = d;
  const int tx = copies / ty;
  const int n = tile.tile_size;
  const double w = tile.walls[1] - tile.walls[0], h = tile.walls[3] - tile.walls[2];
  const double x0 = tile.walls[0] + 0.5 * tx * w, y0 = tile.walls[2] + 0.5 * ty * h;
  Packing out;
  out.tile_size = n;
  out.tiles_x = tx;
  out.tiles_y = ty;
  out.dt = tile.dt;
  out.walls[0] = -0.5 * tx * w;
  out.walls[1] = 0.5 * tx * w;
  out.walls[2] = -0.5 * ty * h;
  out.walls[3] = 0.5 * ty * h;
  auto& p = out.particles;
  const std::size_t total = static_cast<std::size_t>(n) * copies;
  p.resize(total);
  for (int cy = 0; cy < ty; ++cy)
    for (int cx = 0; cx < tx; ++cx) {
      const int c = cy * tx + cx;
      for (int i = 0; i < n; ++i) {
        const std::size_t k = static_cast<std::size_t>(c) * n + i;
        const double u = tile.particles.x[i] - tile.walls[0],
                     v = tile.particles.y[i] - tile.walls[2];
        p.x[k] = tile.walls[0] + cx * w + ((cx & 1) ? w - u : u) - x0;
        p.y[k] = tile.walls[2] + cy * h + ((cy & 1) ? h - v : v) - y0;
        p.radius[k] = tile.particles.radius[i];
        p.mass[k] = tile.particles.mass[i];
        p.inertia[k] = tile.particles.inertia[i];
        p.id[k] = c * n + tile.particles.id[i];
      }
    }
  return out;
}

/// LAMMPS data file (atom_style sphere: id type diameter density x y z) of the packing, and
/// next to it `<path>.vars`, a LAMMPS include file with the walls and the timestep. LAMMPS
/// 29Sep2021 (Debian 12) turns the density column into a mass as 4/3 pi r^3 rho in 2D as in
/// 3D (AtomVecSphere::data_atom_post), so the column holds m / (4/3 pi r^3): the masses
/// LAMMPS computes equal gavel's m = rho pi r^2 (unit thickness) to rounding.
inline void writeLammpsData(const Packing& packing, const std::string& path, double timestep) {
  constexpr double pi = 3.14159265358979323846; // LAMMPS' MY_PI
  const auto& p = packing.particles;
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double margin = 4.0 * r_max; // atoms beyond a fixed ('f') boundary are lost
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("gavel-bench: cannot write " + path);
  std::fprintf(f,
               "LAMMPS data file from gavel-bench: %zu disks (%d x %d tiles of %d), walls "
               "%.17g %.17g %.17g %.17g\n\n",
               p.size(), packing.tiles_x, packing.tiles_y, packing.tile_size, packing.walls[0],
               packing.walls[1], packing.walls[2], packing.walls[3]);
  std::fprintf(f, "%zu atoms\n1 atom types\n\n", p.size());
  std::fprintf(f, "%.17g %.17g xlo xhi\n", packing.walls[0] - margin, packing.walls[1] + margin);
  std::fprintf(f, "%.17g %.17g ylo yhi\n", packing.walls[2] - margin, packing.walls[3] + margin);
  std::fprintf(f, "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double density = p.mass[i] / (4.0 * pi / 3.0 * r * r * r);
    std::fprintf(f, "%d 1 %.17g %.17g %.17g %.17g 0\n", p.id[i] + 1, 2.0 * r, density, p.x[i],
                 p.y[i]);
  }
  std::fclose(f);
  const std::string vars = path + ".vars";
  std::FILE* v = std::fopen(vars.c_str(), "w");
  if (!v) throw Error("gavel-bench: cannot write " + vars);
  double mass = 0.0;
  for (double m : p.mass) mass += m;
  std::fprintf(v, "# walls and timestep of %s (gavel-bench)\n", path.c_str());
  std::fprintf(v, "variable wall_left equal %.17g\n", packing.walls[0]);
  std::fprintf(v, "variable wall_right equal %.17g\n", packing.walls[1]);
  std::fprintf(v, "variable wall_bottom equal %.17g\n", packing.walls[2]);
  std::fprintf(v, "variable wall_top equal %.17g\n", packing.walls[3]);
  std::fprintf(v, "variable timestep equal %.17g\n", timestep);
  std::fprintf(v, "variable gavel_mass equal %.17g\n", mass);
  std::fclose(v);
}

} // namespace gavel::bench
