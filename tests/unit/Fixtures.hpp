#pragma once
// Small builders shared by the kernel tests: particle sets and systems with known properties.
#include "host/DiskPlacement.hpp"
#include "host/System.hpp"
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace gavel::test {

using host::addDisk;
using host::randomDisks;

/// A jammed packing at wall stress ~sigma on all four walls: random sequential placement at
/// packing fraction 0.5, squeezed by the walls with strong damping and low friction, then held
/// by servo walls until quiet. Computed once per (n, seed, sigma) on the host and cached.
struct PreparedPacking {
  host::HostParticles particles;
  double walls[4]; ///< x_l, x_r, y_b, y_t [m]
  double dt;       ///< default timestep [s]
};

inline const PreparedPacking& preparedPacking(int n, std::uint64_t seed, double sigma = 1.0e5) {
  struct Key {
    int n;
    std::uint64_t seed;
    double sigma;
  };
  static std::vector<std::pair<Key, PreparedPacking>> cache;
  for (const auto& entry : cache)
    if (entry.first.n == n && entry.first.seed == seed && entry.first.sigma == sigma)
      return entry.second;
  using Space = Kokkos::DefaultHostExecutionSpace;
  const double w = std::sqrt(n * 3.14159265358979323846 * 1.0133e-6 / 0.5 / 2.0);
  const auto p = randomDisks(n, w, 2 * w, 0.8e-3, 1.2e-3, 1.96e15, seed);
  host::SystemParameters params;
  params.contact.friction = 0.0; // frictionless: a jammed state that is stable at any mu
  params.damping.translational = params.damping.rotational = 0.7;
  host::System<Space> s(Space(), params, p);
  s.setWalls(-0.5 * w, 0.5 * w, -w, w);
  double m_min = 1e300;
  for (double m : p.mass) m_min = std::min(m_min, m);
  // the static bound with Z = 6 of docs/method.md section 4.1
  const double dt = 0.8 * std::sqrt(m_min / 12.0e9);
  s.setTimestep(dt);
  auto& c = s.control();
  // squeeze to packing fraction ~0.80 (below jamming) in 20000 steps
  const double shrink = 1.0 - std::sqrt(0.5 / 0.80);
  const double v = 0.5 * shrink * w / (20000 * dt);
  c.wall_prescribed_velocity[kernels::kLeft] = v;
  c.wall_prescribed_velocity[kernels::kRight] = -v;
  c.wall_prescribed_velocity[kernels::kBottom] = 2 * v;
  c.wall_prescribed_velocity[kernels::kTop] = -2 * v;
  s.pushControl();
  s.advance(20000);
  // servo on all four walls until the stress is reached and the packing is quiet
  for (int k = 0; k < kernels::kWallCount; ++k) {
    c.wall_mode[k] = static_cast<int>(kernels::WallMode::Servo);
    c.wall_target_stress[k] = sigma;
  }
  c.servo_reference_overlap = sigma / 1.0e9 * 2.0e-3;
  c.servo_search = 5.0; // move in fast while a wall has no contact
  c.servo_cap = 20.0;
  s.pushControl();
  s.advance(20000);
  c.servo_search = 0.01;
  c.servo_cap = 0.1;
  s.pushControl();
  s.advance(40000);
  s.zeroVelocities();
  PreparedPacking out;
  out.particles = s.hostParticles();
  for (int k = 0; k < kernels::kWallCount; ++k)
    out.walls[k] = s.control().kinematics.wall_position[k];
  out.dt = dt;
  cache.push_back({Key{n, seed, sigma}, out});
  return cache.back().second;
}

/// `nx` x `ny` copies of a prepared packing side by side (particles on a tile's boundary touch
/// its wall within ~1e-7 m, so neighbouring tiles meet with overlaps of that order): a larger
/// dense confined packing without preparing it. IDs are renumbered tile by tile.
inline PreparedPacking tiledPacking(const PreparedPacking& tile, int nx, int ny) {
  PreparedPacking out;
  const double w = tile.walls[1] - tile.walls[0], h = tile.walls[3] - tile.walls[2];
  const auto& p = tile.particles;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (std::size_t k = 0; k < p.size(); ++k) {
        out.particles.x.push_back(p.x[k] + i * w);
        out.particles.y.push_back(p.y[k] + j * h);
        out.particles.vx.push_back(0);
        out.particles.vy.push_back(0);
        out.particles.omega.push_back(0);
        out.particles.radius.push_back(p.radius[k]);
        out.particles.mass.push_back(p.mass[k]);
        out.particles.inertia.push_back(p.inertia[k]);
        out.particles.fx.push_back(0);
        out.particles.fy.push_back(0);
        out.particles.torque.push_back(0);
        out.particles.id.push_back(static_cast<int>(out.particles.id.size()));
      }
  out.walls[0] = tile.walls[0];
  out.walls[1] = tile.walls[0] + nx * w;
  out.walls[2] = tile.walls[2];
  out.walls[3] = tile.walls[2] + ny * h;
  out.dt = tile.dt;
  return out;
}

/// The particles in another memory order: particle i of the result is particle order[i] of p.
inline host::HostParticles gathered(const host::HostParticles& p,
                                    const std::vector<std::size_t>& order) {
  host::HostParticles q;
  q.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t k = order[i];
    for (auto m :
         {&host::HostParticles::x, &host::HostParticles::y, &host::HostParticles::vx,
          &host::HostParticles::vy, &host::HostParticles::omega, &host::HostParticles::radius,
          &host::HostParticles::mass, &host::HostParticles::inertia, &host::HostParticles::fx,
          &host::HostParticles::fy, &host::HostParticles::torque})
      (q.*m)[i] = (p.*m)[k];
    q.id[i] = p.id[k];
  }
  return q;
}

/// The particles ordered by global ID (IDs 0 .. n-1).
inline host::HostParticles byId(const host::HostParticles& p) {
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) order[static_cast<std::size_t>(p.id[i])] = i;
  return gathered(p, order);
}

/// Bitwise equality of doubles (distinguishes nothing finer than the bit pattern).
inline bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

/// Positions, velocities, spins, forces and torques (and the IDs) that differ in bits between
/// two particle sets of the same memory order.
inline long particleDifferences(const host::HostParticles& p, const host::HostParticles& q) {
  long differ = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    differ += p.id[i] != q.id[i];
    for (auto m : {&host::HostParticles::x, &host::HostParticles::y, &host::HostParticles::vx,
                   &host::HostParticles::vy, &host::HostParticles::omega, &host::HostParticles::fx,
                   &host::HostParticles::fy, &host::HostParticles::torque})
      differ += !sameBits((p.*m)[i], (q.*m)[i]);
  }
  return differ;
}

/// The walls of the step tests' biaxial protocol: left and right servo-controlled at 1e5 N/m
/// (delta_ref = 2e-7 m), bottom and top platens at `platen_speed` [m/s].
inline void setBiaxialWalls(kernels::ControlState& c, double platen_speed) {
  c.wall_mode[kernels::kLeft] = c.wall_mode[kernels::kRight] =
      static_cast<int>(kernels::WallMode::Servo);
  c.wall_target_stress[kernels::kLeft] = c.wall_target_stress[kernels::kRight] = 1e5;
  c.servo_reference_overlap = 2e-7;
  c.wall_mode[kernels::kBottom] = c.wall_mode[kernels::kTop] =
      static_cast<int>(kernels::WallMode::Platen);
  c.platen_speed = platen_speed;
}

/// The gate on, with the particle count and mean mass [kg] of `particles` for K_D.
inline void enableGate(kernels::ControlState& c, const host::HostParticles& particles) {
  c.gate_enabled = 1;
  const int n = static_cast<int>(particles.size());
  c.particle_count = n;
  double mass = 0;
  for (double m : particles.mass) mass += m;
  c.mean_mass = mass / n;
}

} // namespace gavel::test
