// gavel._gavel: the compiled half of the Python package (python/gavel/__init__.py is the other).
// It binds the project's own C++ libraries, never a second implementation:
//   - the estimators of the analysis library (analysis/PowerLawFit, ConditionalAverage,
//     Interevent, BiTest), on 1-D sequences of floats (numpy arrays included);
//   - `gavel run` of the host library (host/run/RunCommand), with a progress observer and a stop
//     request in place of the terminal's status line and Ctrl-C;
//   - the run files' advisory lock (core/FileLock), so that a reader in Python refuses a file
//     that a run is writing, as `gavel info` does.
// Every gavel::Error reaches Python as gavel.Error, a subclass of ValueError, with its message.
#include "analysis/BiTest.hpp"
#include "analysis/ConditionalAverage.hpp"
#include "analysis/Interevent.hpp"
#include "analysis/LogBins.hpp"
#include "analysis/PowerLawFit.hpp"
#include "core/Error.hpp"
#include "core/FileLock.hpp"
#include "host/config/Config.hpp"
#include "host/run/RunCommand.hpp"

#include <Kokkos_Core.hpp>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "host/GavelVersion.hpp"

namespace py = pybind11;
using namespace gavel;

namespace {

/// Any sequence of numbers (numpy array, list, pandas Series), converted to contiguous float64.
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> toVector(const Doubles& a, const char* name) {
  if (a.ndim() != 1)
    throw Error(std::string("gavel.analysis: ") + name + " must be one-dimensional, got " +
                std::to_string(a.ndim()) + " dimensions");
  return std::vector<double>(a.data(), a.data() + a.size());
}

py::array_t<double> toArray(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::array_t<std::int64_t> toArray(const std::vector<std::size_t>& v) {
  py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
  auto* out = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<std::int64_t>(v[i]);
  return a;
}

py::dict fitDict(const analysis::PowerLawFit& f) {
  py::dict d;
  d["method"] = analysis::toString(f.method);
  d["exponent"] = f.exponent;
  d["error"] = f.error;
  d["n"] = f.events;
  d["xmin"] = f.x_min;
  d["xmax"] = f.x_max;
  d["log_likelihood"] = f.log_likelihood;
  return d;
}

// ---- Kokkos: initialised once per process on the first run, finalised at exit ----------------

void ensureKokkos() {
  if (Kokkos::is_initialized()) return;
  // as the gavel executable: threads from OMP_NUM_THREADS, binding off unless asked for
  setenv("OMP_PROC_BIND", "false", 0);
  int argc = 1;
  char name[] = "gavel";
  char* argv[] = {name, nullptr};
  Kokkos::initialize(argc, argv);
}

void finalizeKokkos() {
  if (Kokkos::is_initialized()) Kokkos::finalize();
}

/// Restores the process's handlers of SIGINT, SIGTERM and SIGHUP (Python's) when a run, which
/// installs its own, ends.
class SignalHandlersGuard {
public:
  SignalHandlersGuard() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], nullptr, &_saved[k]);
  }
  ~SignalHandlersGuard() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &_saved[k], nullptr);
  }
  SignalHandlersGuard(const SignalHandlersGuard&) = delete;
  SignalHandlersGuard& operator=(const SignalHandlersGuard&) = delete;

private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction _saved[3];
};

/// `gavel run` in this process. Returns runCommand's exit status; an exception raised by the
/// progress callback stops the run as SIGINT does (loading: after a checkpoint) and is raised
/// again once the run has ended.
int run(const std::string& target, const std::string& out, const std::vector<std::string>& sets,
        const std::string& resume, bool overwrite, bool quiet, std::optional<double> until_strain,
        std::int64_t stop_at_step, std::optional<double> max_wall_time, py::object progress,
        double progress_interval) {
  host::RunOptions options;
  options.target = target;
  options.out = out;
  options.sets = sets;
  options.resume = resume;
  options.overwrite = overwrite;
  options.quiet = quiet;
  if (until_strain) {
    options.until_strain = *until_strain;
    options.until_strain_given = true;
  }
  options.stop_at_step = stop_at_step;
  if (max_wall_time) options.max_wall_time = *max_wall_time;
  if (!(progress_interval >= 0))
    throw Error("gavel.run: progress_interval must be a number of seconds >= 0, got " +
                std::to_string(progress_interval));
  options.on_progress_interval = progress_interval;
  std::optional<py::error_already_set> raised;
  if (!progress.is_none()) {
    options.on_progress = [&](const host::ProgressReport& r) {
      py::gil_scoped_acquire gil;
      if (raised) return;
      try {
        py::dict d;
        d["stage"] = r.stage;
        d["step"] = r.step;
        d["strain"] = r.strain_y;
        d["events"] = r.avalanches;
        d["steps_per_second"] = r.steps_per_second;
        d["fraction"] = r.fraction;
        d["elapsed"] = r.elapsed;
        progress(d);
      } catch (py::error_already_set& e) {
        raised.emplace(std::move(e));
        host::requestRunStop(SIGINT);
      }
    };
  }
  // runCommand keeps its stop request and deadline in process-wide state: one run at a time
  // (another thread, or a progress callback, starting a second one is refused)
  static std::atomic<bool> running{false};
  if (running.exchange(true))
    throw Error("gavel.run: another run is in progress in this process; one run at a time");
  struct Done {
    ~Done() { running = false; }
  } done;
  ensureKokkos();
  int status = 0;
  {
    SignalHandlersGuard handlers;
    py::gil_scoped_release release;
    status = host::runCommand(options);
  }
  if (raised) throw std::move(*raised);
  return status;
}

/// A shared lock on a run file for the life of a gavel.RunFile (core/FileLock.hpp).
class ReadLock {
public:
  explicit ReadLock(const std::string& path)
      : _lock(FileLock::acquire(path, FileLock::Mode::Shared, "gavel.open")) {}
  void release() { _lock.release(); }
  bool held() const { return _lock.held(); }

private:
  FileLock _lock;
};

} // namespace

PYBIND11_MODULE(_gavel, m) {
  m.doc() = "gavel's C++ libraries: the analysis estimators, `gavel run`, the run-file lock";
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (Error const& e) {
      error(e.what());
    }
  });

  m.attr("__version__") = GAVEL_VERSION;
  m.attr("git_commit") = GAVEL_GIT_COMMIT;
  m.def("backends", &host::availableBackends, "the Kokkos execution spaces compiled in");
  m.def("preset_names", &host::presetNames, "the built-in presets");
  m.def("preset_table", &host::formatPresetTable, "the table `gavel presets` prints");

  m.def("run", &run, py::arg("target"), py::arg("out"), py::arg("sets"), py::arg("resume"),
        py::arg("overwrite"), py::arg("quiet"), py::arg("until_strain"), py::arg("stop_at_step"),
        py::arg("max_wall_time"), py::arg("progress"), py::arg("progress_interval"),
        "host::runCommand (gavel run); returns its exit status");
  m.def("finalize", &finalizeKokkos, "Kokkos::finalize, once no run is left (atexit)");

  py::class_<ReadLock>(m, "ReadLock")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("release", &ReadLock::release)
      .def_property_readonly("held", &ReadLock::held);

  // ---- analysis ----------------------------------------------------------------------------
  m.def(
      "fit_truncated_power_law",
      [](const Doubles& x, double xmin, double xmax, std::size_t minimum_events) {
        return fitDict(
            analysis::fitTruncatedPowerLaw(toVector(x, "x"), xmin, xmax, minimum_events));
      },
      py::arg("x"), py::arg("xmin"), py::arg("xmax"), py::arg("minimum_events") = 10);
  m.def(
      "fit_untruncated_power_law",
      [](const Doubles& x, double xmin, bool unbiased, std::size_t minimum_events) {
        return fitDict(
            analysis::fitUntruncatedPowerLaw(toVector(x, "x"), xmin, unbiased, minimum_events));
      },
      py::arg("x"), py::arg("xmin"), py::arg("unbiased") = false, py::arg("minimum_events") = 10);
  m.def("truncated_power_law_cdf", &analysis::truncatedPowerLawCdf, py::arg("x"), py::arg("alpha"),
        py::arg("xmin"), py::arg("xmax"));
  m.def("truncated_power_law_density", &analysis::truncatedPowerLawDensity, py::arg("x"),
        py::arg("alpha"), py::arg("xmin"), py::arg("xmax"));

  m.def(
      "conditional_average",
      [](const Doubles& x, const Doubles& y, double bins_per_decade, double anchor,
         std::optional<double> lowest, std::optional<double> highest) {
        const auto xs = toVector(x, "x"), ys = toVector(y, "y");
        if (lowest.has_value() != highest.has_value())
          throw Error("gavel.analysis.conditional_average: give both lowest and highest, or "
                      "neither (then the bins cover the positive values of x)");
        const auto bins =
            lowest ? analysis::LogBins::covering(*lowest, *highest, bins_per_decade, anchor)
                   : analysis::LogBins::coveringValues(xs, bins_per_decade, anchor);
        const auto c = analysis::conditionalAverage(xs, ys, bins);
        py::dict d;
        d["lower_edge"] = toArray(c.lower_edge);
        d["upper_edge"] = toArray(c.upper_edge);
        d["centre"] = toArray(c.centre);
        d["count"] = toArray(c.count);
        d["mean"] = toArray(c.mean);
        d["standard_deviation"] = toArray(c.standard_deviation);
        d["standard_error"] = toArray(c.standard_error);
        return d;
      },
      py::arg("x"), py::arg("y"), py::arg("bins_per_decade") = 5.0, py::arg("anchor") = 1.0,
      py::arg("lowest") = py::none(), py::arg("highest") = py::none());

  m.def(
      "thresholds_for_fractions",
      [](const Doubles& energy, const std::vector<double>& fractions) {
        return analysis::thresholdsForFractions(toVector(energy, "energy"), fractions);
      },
      py::arg("energy"), py::arg("fractions"));
  m.def(
      "interevent",
      [](const Doubles& onset_strain, const Doubles& energy, double threshold,
         std::size_t minimum_events) {
        const auto s =
            analysis::intereventSet(toVector(onset_strain, "onset_strain"),
                                    toVector(energy, "energy"), threshold, minimum_events);
        py::dict d;
        d["threshold"] = s.threshold;
        d["events_total"] = s.events_total;
        d["events_kept"] = s.events_kept;
        d["fraction_kept"] = s.fraction_kept;
        d["onset_strain"] = toArray(s.onset_strain);
        d["interval"] = toArray(s.interval);
        d["mean_interval"] = s.mean_interval;
        d["rescaled"] = toArray(s.rescaled);
        d["first_quartile_fraction"] = s.first_quartile_fraction;
        d["first_quartile_ratio"] = s.first_quartile_ratio;
        return d;
      },
      py::arg("onset_strain"), py::arg("energy"), py::arg("threshold"),
      py::arg("minimum_events") = 10);

  m.def(
      "bi_test",
      [](const Doubles& times, const std::string& range, const std::vector<double>& confidences,
         std::size_t minimum_events) {
        analysis::BiTestRange r;
        if (range == "strict")
          r = analysis::BiTestRange::Strict;
        else if (range == "available")
          r = analysis::BiTestRange::Available;
        else
          throw Error("gavel.analysis.bi_test: range must be 'strict' or 'available', got '" +
                      range + "'");
        const auto b = analysis::biTest(toVector(times, "times"), r, confidences, minimum_events);
        py::dict d;
        d["range"] = analysis::toString(b.range);
        d["events"] = b.events;
        d["skipped"] = b.skipped;
        d["h"] = toArray(b.h);
        d["n"] = b.ks.n;
        d["statistic"] = b.ks.statistic;
        d["d_plus"] = b.ks.d_plus;
        d["d_minus"] = b.ks.d_minus;
        d["signed_deviation"] = b.ks.signed_deviation;
        d["deviation_location"] = b.ks.deviation_location;
        d["p_value"] = b.p_value;
        d["sign"] = std::string(1, b.sign);
        py::list critical;
        for (auto const& c : b.critical_values) {
          py::dict e;
          e["confidence"] = c.confidence;
          e["critical_value"] = c.critical_value;
          e["asymptotic_critical_value"] = c.asymptotic_critical_value;
          e["rejected"] = c.rejected;
          critical.append(e);
        }
        d["critical_values"] = critical;
        return d;
      },
      py::arg("times"), py::arg("range") = "strict",
      py::arg("confidences") = std::vector<double>{0.95, 0.9995}, py::arg("minimum_events") = 10);
}
