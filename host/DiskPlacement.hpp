#pragma once
/// \file DiskPlacement.hpp
/// Particle sets without overlaps for tests and benchmarks: one disk of given density, and random
/// sequential placement in a box. Host data only (HostParticles of host/System.hpp).
#include "core/Error.hpp"
#include "host/System.hpp"
#include <algorithm>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace gavel::host {

/// A disk of radius r and areal density rho (unit thickness): m = rho pi r^2, I = m r^2 / 2.
inline void addDisk(HostParticles& p, double x, double y, double r, double rho, double vx = 0,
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
/// [-w/2, w/2] x [-h/2, h/2] without overlaps (rejection, the overlaps checked on a bucket grid).
/// The radii and positions come from std::uniform_real_distribution, whose numbers may differ
/// between standard libraries.
inline HostParticles randomDisks(int n, double w, double h, double r_min, double r_max, double rho,
                                 std::uint64_t seed, double gap = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(r_min, r_max), ux(-0.5 * w, 0.5 * w),
      uy(-0.5 * h, 0.5 * h);
  HostParticles p;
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

} // namespace gavel::host
