// Verlet list against a brute-force O(N^2) oracle, capacity growth, and bitwise invariance of
// the forces under a forced rebuild and a reordering (docs/method.md sections 10 and 12.5).
#include "host/Timestep.hpp"
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <algorithm>
#include <catch2/catch.hpp>
#include <map>
#include <memory>
#include <random>
#include <set>

namespace {

using namespace gavel;

/// Uniform random positions (overlaps allowed), radii uniform in [0.8, 1.2] mm, plus pairs
/// placed exactly at the cutoff distance along an axis and disks touching the walls.
host::HostParticles listTestSet(int n, double skin, std::uint64_t seed, double& half_w,
                                double& half_h) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(0.8e-3, 1.2e-3);
  const double area = n * 3.14159265358979323846 * 1.0133e-6 / 0.8; // packing fraction ~0.8
  half_w = 0.5 * std::sqrt(area / 2.0);
  half_h = 2.0 * half_w;
  std::uniform_real_distribution<double> ux(-half_w, half_w), uy(-half_h, half_h);
  host::HostParticles p;
  const int exact = n / 20, walls = n / 20;
  while (static_cast<int>(p.size()) < n - 2 * exact - walls) {
    test::addDisk(p, ux(rng), uy(rng), ur(rng), 1.0);
  }
  for (int k = 0; k < exact; ++k) { // a pair exactly at the cutoff r_i + r_j + s
    const double ri = ur(rng), rj = ur(rng), x = ux(rng) * 0.9, y = uy(rng) * 0.9;
    test::addDisk(p, x, y, ri, 1.0);
    if (k % 2 == 0)
      test::addDisk(p, x + (ri + rj + skin), y, rj, 1.0);
    else
      test::addDisk(p, x, y + (ri + rj + skin), rj, 1.0);
  }
  for (int k = 0; k < walls; ++k) { // touching one of the four walls
    const double r = ur(rng);
    switch (k % 4) {
    case 0:
      test::addDisk(p, -half_w + r, uy(rng), r, 1.0);
      break;
    case 1:
      test::addDisk(p, half_w - r, uy(rng), r, 1.0);
      break;
    case 2:
      test::addDisk(p, ux(rng), -half_h + r, r, 1.0);
      break;
    default:
      test::addDisk(p, ux(rng), half_h - r, r, 1.0);
      break;
    }
  }
  return p;
}

template <class Space>
void checkAgainstOracle(const host::System<Space>& system, double skin) {
  const auto h = system.hostParticles();
  const int n = static_cast<int>(h.size());
  // oracle over global IDs
  std::vector<int> index_of(n);
  for (int i = 0; i < n; ++i) index_of[h.id[i]] = i;
  auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), system.neighbors().count);
  auto partner =
      Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), system.neighbors().partner);
  auto partner_id =
      Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), system.neighbors().partner_id);
  long listed = 0, expected_pairs = 0, at_cutoff = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<int> expected;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = h.x[j] - h.x[i], dy = h.y[j] - h.y[i];
      if (kernels::withinCutoff(dx, dy, h.radius[i], h.radius[j], skin))
        expected.push_back(h.id[j]);
      const double c = h.radius[i] + h.radius[j] + skin;
      if (dx * dx + dy * dy == c * c) ++at_cutoff;
    }
    std::sort(expected.begin(), expected.end());
    std::vector<int> got;
    for (int s = 0; s < count(i); ++s) {
      got.push_back(partner_id(i, s));
      REQUIRE(h.id[partner(i, s)] == partner_id(i, s)); // index and ID agree
    }
    INFO("particle " << h.id[i]);
    REQUIRE(std::is_sorted(got.begin(), got.end()));
    REQUIRE(got == expected);
    listed += static_cast<long>(got.size());
    expected_pairs += static_cast<long>(expected.size());
  }
  CHECK(listed == expected_pairs);
  CHECK(listed > 3L * n); // a dense set, several neighbours each
  INFO("pairs exactly at the cutoff (excluded by both): " << at_cutoff / 2);
}

/// A jammed packing (Fixtures.hpp) loaded by the platens with friction for 3000 steps, so
/// that the contacts carry tangential history.
template <class Space>
std::unique_ptr<host::System<Space>> loadedSystem(bool reorder) {
  const auto& prep = test::preparedPacking(300, 4321);
  host::SystemParameters params;
  params.reorder = reorder;
  params.batch_steps = 500;
  auto s = std::make_unique<host::System<Space>>(Space(), params, prep.particles);
  s->setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  s->setTimestep(prep.dt);
  auto& c = s->control();
  c.wall_mode[kernels::kBottom] = c.wall_mode[kernels::kTop] =
      static_cast<int>(kernels::WallMode::Platen);
  c.platen_speed = 0.5 * 1e-3 * (prep.walls[3] - prep.walls[2]) / (3000 * prep.dt);
  s->pushControl();
  s->advance(3000);
  return s;
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Verlet list equals a brute-force oracle", "[neighbors]",
                        gavel::test::Backends) {
  for (int n : {100, 1000, 5000}) {
    double hw, hh;
    const double skin = 2.0e-4;
    const auto p = listTestSet(n, skin, 77 + n, hw, hh);
    for (bool reorder : {false, true}) {
      host::SystemParameters params;
      params.skin = skin;
      params.reorder = reorder;
      host::System<TestType> system(TestType(), params, p);
      system.setWalls(-hw, hw, -hh, hh);
      system.rebuildNeighbors();
      INFO("N = " << n << ", reorder " << reorder);
      checkAgainstOracle(system, skin);
    }
  }
}

TEMPLATE_LIST_TEST_CASE("Neighbour capacity overflow is detected and the arrays grow",
                        "[neighbors]", gavel::test::Backends) {
  double hw, hh;
  const double skin = 2.0e-4;
  const auto p = listTestSet(1000, skin, 5, hw, hh);
  host::SystemParameters params;
  params.skin = skin;
  params.neighbor_capacity = 2;
  host::System<TestType> system(TestType(), params, p);
  CHECK(system.neighborCapacity() > 2);
  checkAgainstOracle(system, skin);
}

TEMPLATE_LIST_TEST_CASE("A forced rebuild and a reordering leave every force bitwise unchanged",
                        "[neighbors]", gavel::test::Backends) {
  auto a = loadedSystem<TestType>(true);
  auto b = loadedSystem<TestType>(true);
  auto c = loadedSystem<TestType>(false);
  const auto obs = a->observe();
  INFO("contacts " << obs.contacts << ", sliding " << obs.sliding);
  REQUIRE(obs.contacts > 300);
  b->rebuildNeighbors(true); // reorders
  c->rebuildNeighbors(false);
  for (auto* s : {a.get(), b.get(), c.get()}) s->advance(1);
  auto byId = [](const host::HostParticles& h) {
    std::vector<std::size_t> at(h.size());
    for (std::size_t i = 0; i < h.size(); ++i) at[h.id[i]] = i;
    return at;
  };
  const auto ha = a->hostParticles(), hb = b->hostParticles(), hc = c->hostParticles();
  const auto ia = byId(ha), ib = byId(hb), ic = byId(hc);
  long differ = 0, nonzero_torque = 0;
  for (std::size_t id = 0; id < ha.size(); ++id) {
    for (const auto* h : {&hb, &hc}) {
      const auto& idx = (h == &hb) ? ib : ic;
      const std::size_t j = idx[id], i = ia[id];
      if (!test::sameBits(ha.fx[i], h->fx[j]) || !test::sameBits(ha.fy[i], h->fy[j]) ||
          !test::sameBits(ha.torque[i], h->torque[j]) || !test::sameBits(ha.x[i], h->x[j]) ||
          !test::sameBits(ha.vy[i], h->vy[j]) || !test::sameBits(ha.omega[i], h->omega[j]))
        ++differ;
    }
    if (ha.torque[ia[id]] != 0.0) ++nonzero_torque;
  }
  CHECK(nonzero_torque > 150); // tangential history is in play
  CHECK(differ == 0);
}
