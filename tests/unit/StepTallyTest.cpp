// The wall-force tally (kernels/StepTally.hpp): an exact fixed-point sum, so its bits do not
// depend on the order or grouping of the reduction, and it equals the sum of the contact forces
// to 2^-64 N; a total beyond its range (a sample blown apart, whose forces the kernel flags)
// wraps instead of being undefined behaviour (the sanitizer build of this test fails otherwise).
#include "kernels/StepTally.hpp"
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

using gavel::kernels::StepTally;

/// The tally of forces[first, last) on wall 0, added in the order given.
StepTally tallyOf(const std::vector<double>& forces, std::size_t first, std::size_t last) {
  StepTally t;
  for (std::size_t i = first; i < last; ++i) t.addWallForce(0, forces[i]);
  return t;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

} // namespace

TEST_CASE("StepTally: the wall force is exact and independent of the reduction order") {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> magnitude(-6.0, 4.0); // forces 1e-6 to 1e4 N
  std::vector<double> forces(5000);
  for (double& f : forces) f = std::pow(10.0, magnitude(rng));

  const double in_order = tallyOf(forces, 0, forces.size()).wallForce(0);
  // the same forces in reverse, and as 7 blocks joined with operator+= in reverse block order
  std::vector<double> reversed(forces.rbegin(), forces.rend());
  const double backwards = tallyOf(reversed, 0, reversed.size()).wallForce(0);
  StepTally joined;
  const std::size_t block = 737;
  for (std::size_t first = (forces.size() / block) * block;; first -= block) {
    joined += tallyOf(forces, first, std::min(first + block, forces.size()));
    if (first == 0) break;
  }
  CHECK(sameBits(in_order, backwards));
  CHECK(sameBits(in_order, joined.wallForce(0)));

  // an independent reference: the forces summed in long double after sorting by magnitude
  std::vector<double> sorted(forces);
  std::sort(sorted.begin(), sorted.end());
  long double reference = 0.0L;
  for (double f : sorted) reference += f;
  // each force is truncated to 2^-64 N (its fixed-point value), 5000 of them: under 3e-16 N
  CHECK(std::fabs(static_cast<long double>(in_order) - reference) <=
        std::fabs(reference) * 4.0e-16L + 5000 * std::ldexp(1.0L, -64));
}

TEST_CASE("StepTally: a force of 2^31 N per contact on 64 contacts wraps without overflow") {
  StepTally t;
  for (int i = 0; i < 64; ++i) t.addWallForce(gavel::kernels::kTop, 1.0e300);
  StepTally u;
  u += t;
  u += t;
  // beyond the range |F_w| < 2^32 N the value is meaningless but defined and finite
  CHECK(std::isfinite(u.wallForce(gavel::kernels::kTop)));
  // inside the range: 1 N and 2^31 - 1 N exactly
  StepTally small;
  small.addWallForce(gavel::kernels::kLeft, 1.0);
  small.addWallForce(gavel::kernels::kLeft, 2147483646.0);
  CHECK(small.wallForce(gavel::kernels::kLeft) == 2147483647.0);
}
