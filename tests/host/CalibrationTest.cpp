// The compaction-friction search (host/run/Calibration.hpp) on fake, monotone porosity functions
// with a known root: it brackets the target, converges within its tolerance, and says clearly
// why it stopped when the target lies outside the porosities that compaction can reach.
#include "host/run/Calibration.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

namespace {

using gavel::host::FrictionCalibration;

/// A fake preparation: porosity 0.15 at mu = 0, rising towards 0.25 as mu grows [1].
double fakePorosity(double mu) {
  return 0.15 + 0.1 * (1.0 - std::exp(-mu / 0.3));
}

/// Runs the search on `porosity`; returns the frictions tried in order.
std::vector<double> search(FrictionCalibration& c, const std::function<double(double)>& porosity) {
  std::vector<double> tried;
  while (c.searching()) {
    tried.push_back(c.friction());
    c.record(porosity(c.friction()));
  }
  return tried;
}

} // namespace

TEST_CASE("Calibration: brackets the target porosity and converges to the known root") {
  const double target = 0.2, tolerance = 1.0e-4;
  const double root = -0.3 * std::log(1.0 - (target - 0.15) / 0.1); // 0.3 ln 2 = 0.2079
  FrictionCalibration c(target, tolerance, /*start=*/0.05, /*iterations=*/20);
  const auto tried = search(c, fakePorosity);
  REQUIRE(c.outcome() == FrictionCalibration::Outcome::Converged);
  CHECK(c.failure().empty());
  CHECK(std::fabs(fakePorosity(c.friction()) - target) <= tolerance);
  // within the tolerance in porosity: |mu - root| <= tolerance / min slope over the bracket
  const double slope = 0.1 / 0.3 * std::exp(-0.4 / 0.3);
  CHECK(std::fabs(c.friction() - root) <= tolerance / slope);
  // the doubling from 0.05 until the first too loose trial: 0.05, 0.1, 0.2 are too dense,
  // 0.4 too loose; then every trial lies inside the bracket [0.2, 0.4], which holds the root
  REQUIRE(tried.size() >= 5);
  CHECK(tried[0] == 0.05);
  CHECK(tried[1] == 0.1);
  CHECK(tried[2] == 0.2);
  CHECK(tried[3] == 0.4);
  for (std::size_t k = 4; k < tried.size(); ++k) {
    INFO("trial " << k << ": mu = " << tried[k]);
    CHECK(tried[k] > 0.2);
    CHECK(tried[k] < 0.4);
  }
  CHECK(c.lower() <= root);
  CHECK((c.upper() < 0 || c.upper() >= root));
  // the secant step converges in a handful of trials on a smooth function
  CHECK(tried.size() <= 8);
  CHECK(c.trials() == static_cast<int>(tried.size()));
}

TEST_CASE("Calibration: from mu = 0 the next guess is 0.3, and a first trial above the target "
          "bisects down") {
  {
    FrictionCalibration c(0.2, 1.0e-4, 0.0, 20);
    const auto tried = search(c, fakePorosity);
    REQUIRE(tried.size() >= 2);
    CHECK(tried[0] == 0.0);
    CHECK(tried[1] == 0.3);
    CHECK(c.outcome() == FrictionCalibration::Outcome::Converged);
  }
  {
    // 1.0 gives 0.2357, too loose: no dense trial yet, so bisection of [0, 1]
    FrictionCalibration c(0.2, 1.0e-4, 1.0, 20);
    const auto tried = search(c, fakePorosity);
    REQUIRE(tried.size() >= 3);
    CHECK(tried[1] == 0.5);
    CHECK(tried[2] == 0.25);
    CHECK(c.outcome() == FrictionCalibration::Outcome::Converged);
    CHECK(std::fabs(fakePorosity(c.friction()) - 0.2) <= 1.0e-4);
  }
}

TEST_CASE("Calibration: a target below the reachable porosities is reported, naming the key") {
  // frictionless compaction already gives 0.15 > 0.1: unreachable, after one trial
  FrictionCalibration c(0.1, 1.0e-3, 0.0, 20);
  const auto tried = search(c, fakePorosity);
  CHECK(tried.size() == 1);
  CHECK(c.outcome() == FrictionCalibration::Outcome::TooLooseAtZero);
  const std::string why = c.failure();
  INFO(why);
  CHECK(why.find("sample.porosity = 0.1 ") != std::string::npos);
  CHECK(why.find("mu_comp = 0") != std::string::npos);
  CHECK(why.find("already gives 0.15") != std::string::npos);
  CHECK(why.find("expected a target >= 0.149") != std::string::npos);
}

TEST_CASE("Calibration: a target above the reachable porosities ends after the iterations") {
  // porosity never exceeds 0.25: every trial is too dense, mu doubles 0.1, 0.2, ..., 1.6
  FrictionCalibration c(0.3, 1.0e-3, 0.1, 5);
  const auto tried = search(c, fakePorosity);
  CHECK(tried == std::vector<double>{0.1, 0.2, 0.4, 0.8, 1.6});
  CHECK(c.outcome() == FrictionCalibration::Outcome::Exhausted);
  CHECK(c.upper() < 0); // never bracketed
  const std::string why = c.failure();
  INFO(why);
  CHECK(why.find("preparation.calibration_iterations = 5") != std::string::npos);
  CHECK(why.find("sample.porosity = 0.3") != std::string::npos);
  CHECK(why.find("every trial was too dense, the largest mu_comp = 1.6") != std::string::npos);
  CHECK(why.find("above the reachable range") != std::string::npos);
}
