// Links the installed gavel::analysis: the truncated power-law fit of a few numbers, checked
// against its own likelihood equation, and a compressed column written and read back through
// the installed HDF5 wrapper. Prints "consumer: ok" and returns 0 when every check holds.
#include "analysis/PowerLawFit.hpp"
#include "core/Error.hpp"
#include "core/Hdf5.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

} // namespace

int main(int argc, char** argv) {
  // Ten events on [a, b] = [1, 100]. The maximum-likelihood exponent solves
  //   mean(ln(x/a)) = 1/beta - U/(e^(beta U) - 1),  beta = alpha - 1, U = ln(b/a),
  // and its error is 1/sqrt(n V), V = 1/beta^2 - U^2/(4 sinh^2(beta U/2)).
  const std::vector<double> x = {1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 7.0, 10.0, 15.0, 30.0};
  const double a = 1.0, b = 100.0;
  const auto fit = gavel::analysis::fitTruncatedPowerLaw(x, a, b);
  double mean_u = 0;
  for (double v : x) mean_u += std::log(v / a) / x.size();
  const double u_max = std::log(b / a), beta = fit.exponent - 1.0;
  const double score = mean_u - (1.0 / beta - u_max / std::expm1(beta * u_max));
  const double s = std::sinh(beta * u_max / 2.0);
  const double variance = 1.0 / (beta * beta) - u_max * u_max / (4.0 * s * s);
  const double error = 1.0 / std::sqrt(x.size() * variance);
  std::printf("alpha = %.12g +- %.6g (%zu events)\n", fit.exponent, fit.error, fit.events);
  check(fit.events == x.size(), "every event inside [a, b] counted");
  check(fit.exponent > 1.0 && fit.exponent < 3.0, "alpha in (1, 3)");
  char score_text[32];
  std::snprintf(score_text, sizeof score_text, "%.3g", score);
  check(std::fabs(score) < 1e-10,
        std::string("alpha solves the likelihood equation (score ") + score_text + ")");
  check(std::fabs(fit.error - error) < 1e-9 * error, "sigma_alpha = 1/sqrt(n V(beta))");

  // the HDF5 wrapper that reads run files, through the same package
  const std::string file_name = argc > 1 ? argv[1] : "consumer.h5";
  try {
    std::vector<double> column(5000);
    for (std::size_t i = 0; i < column.size(); ++i) column[i] = 1e5 + 0.5 * static_cast<double>(i);
    {
      auto file = gavel::hdf5::File::create(file_name);
      auto written = file.createColumn<double>("timeseries/stress_y", "N/m", "test", 1024, 1);
      written.append(column);
    }
    auto file = gavel::hdf5::File::open(file_name, gavel::hdf5::Access::ReadOnly);
    const auto dataset = file.openDataset("timeseries/stress_y");
    check(dataset.read<double>() == column, "a deflated column reads back bit for bit");
    check(dataset.unit() == "N/m", "the column keeps its unit");
    check(!gavel::hdf5::deflateAvailable() ||
              dataset.storedBytes() < column.size() * sizeof(double),
          "the column takes less room than its values (" + std::to_string(dataset.storedBytes()) +
              " bytes)");
  } catch (const gavel::Error& e) {
    check(false, std::string("HDF5 wrapper: ") + e.what());
  }
  if (failures == 0) std::printf("consumer: ok\n");
  return failures == 0 ? 0 : 1;
}
