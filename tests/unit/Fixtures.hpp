#pragma once
// Small builders shared by the kernel tests: particle sets and systems with known properties.
#include "host/System.hpp"
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace gavel {
namespace test {

/// A disk of radius r and areal density rho (unit thickness): m = rho pi r^2, I = m r^2 / 2.
inline void addDisk(host::HostParticles& p, double x, double y, double r, double rho, double vx = 0,
                    double vy = 0, double omega = 0) {
  const double m = rho * 3.14159265358979323846 * r * r;
  p.x.push_back(x);
  p.y.push_back(y);
  p.vx.push_back(vx);
  p.vy.push_back(vy);
  p.omega.push_back(omega);
  p.radius.push_back(r);
  p.mass.push_back(m);
  p.inertia.push_back(0.5 * m * r * r);
  p.fx.push_back(0);
  p.fy.push_back(0);
  p.torque.push_back(0);
  p.id.push_back(static_cast<int>(p.id.size()));
}

/// Random sequential placement of n disks with radii uniform in [r_min, r_max] inside the box
/// [-w/2, w/2] x [-h/2, h/2] without overlaps (rejection on a coarse grid-free O(n^2) check).
inline host::HostParticles randomDisks(int n, double w, double h, double r_min, double r_max,
                                       double rho, std::uint64_t seed, double gap = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(r_min, r_max), ux(-0.5 * w, 0.5 * w),
      uy(-0.5 * h, 0.5 * h);
  host::HostParticles p;
  // bucket grid for the overlap checks
  const double cell = 2.0 * r_max + gap;
  const int nx = std::max(1, static_cast<int>(w / cell)),
            ny = std::max(1, static_cast<int>(h / cell));
  std::vector<std::vector<int>> grid(nx * ny);
  auto cellOf = [&](double x, double y) {
    int cx = std::min(nx - 1, std::max(0, static_cast<int>((x + 0.5 * w) / cell)));
    int cy = std::min(ny - 1, std::max(0, static_cast<int>((y + 0.5 * h) / cell)));
    return std::make_pair(cx, cy);
  };
  int attempts = 0;
  while (static_cast<int>(p.size()) < n) {
    if (++attempts > 200 * n) throw Error("randomDisks: box too small for the disks");
    const double r = ur(rng);
    const double x = ux(rng), y = uy(rng);
    if (x - r < -0.5 * w || x + r > 0.5 * w || y - r < -0.5 * h || y + r > 0.5 * h) continue;
    auto c = cellOf(x, y);
    bool ok = true;
    for (int gy = c.second - 1; gy <= c.second + 1 && ok; ++gy)
      for (int gx = c.first - 1; gx <= c.first + 1 && ok; ++gx) {
        if (gx < 0 || gy < 0 || gx >= nx || gy >= ny) continue;
        for (int j : grid[gy * nx + gx]) {
          const double dx = p.x[j] - x, dy = p.y[j] - y, rs = p.radius[j] + r + gap;
          if (dx * dx + dy * dy < rs * rs) {
            ok = false;
            break;
          }
        }
      }
    if (!ok) continue;
    grid[c.second * nx + c.first].push_back(static_cast<int>(p.size()));
    addDisk(p, x, y, r, rho);
  }
  return p;
}

/// A jammed packing at wall stress ~sigma on all four walls: random sequential placement at
/// packing fraction 0.5, squeezed by the walls with strong damping and low friction, then held
/// by servo walls until quiet. Computed once per (n, seed, sigma) on the host and cached.
struct PreparedPacking {
  host::HostParticles particles;
  double walls[4]; ///< x_l, x_r, y_b, y_t [m]
  double dt;       ///< default timestep [s]
};

inline PreparedPacking const& preparedPacking(int n, std::uint64_t seed, double sigma = 1.0e5) {
  struct Key {
    int n;
    std::uint64_t seed;
    double sigma;
  };
  static std::vector<std::pair<Key, PreparedPacking>> cache;
  for (auto const& entry : cache)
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
inline PreparedPacking tiledPacking(PreparedPacking const& tile, int nx, int ny) {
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
inline host::HostParticles gathered(host::HostParticles const& p,
                                    std::vector<std::size_t> const& order) {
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
inline host::HostParticles byId(host::HostParticles const& p) {
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) order[static_cast<std::size_t>(p.id[i])] = i;
  return gathered(p, order);
}

/// Bitwise equality of doubles (distinguishes nothing finer than the bit pattern).
inline bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

} // namespace test
} // namespace gavel
