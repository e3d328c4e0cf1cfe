#pragma once
/// \file Progress.hpp
/// A status line for long runs (stage, strain, avalanches, steps per second, time left): on a
/// terminal redrawn in place at most twice a second; into a log (stderr not a terminal) one
/// line every 30 s; nothing with --quiet. An observer (RunOptions::on_progress, the Python
/// package's progress callback) receives the same state as numbers, --quiet or not.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <unistd.h>

namespace gavel {
namespace host {

/// What an observer of a run receives (Progress::observe).
struct ProgressReport {
  /// "loading", or the preparation stage as the status line names it (e.g. "inflation")
  std::string stage;
  std::int64_t step = 0; ///< steps of the stage's counter (loading: since its start) [steps]
  /// eps_y while loading; NaN during preparation [1]
  double strain_y = std::numeric_limits<double>::quiet_NaN();
  std::int64_t avalanches = -1; ///< catalogued avalanches while loading; -1 during preparation
  /// steps per second of wall time since the previous report of the same stage; NaN at the
  /// first report of a stage [steps/s]
  double steps_per_second = std::numeric_limits<double>::quiet_NaN();
  /// part of the stage done, in [0, 1] (loading: eps_y / loading.until_strain, at most 1); NaN:
  /// unknown
  double fraction = std::numeric_limits<double>::quiet_NaN();
  double elapsed = 0.0; ///< wall time since the command started [s]
};

class Progress {
public:
  explicit Progress(bool quiet)
      : _quiet(quiet)
      , _tty(isatty(fileno(stderr)) != 0) {}

  /// A message on its own line (stage changes, results), unless quiet.
  void note(std::string const& line) {
    if (_quiet) return;
    clear();
    std::fprintf(stderr, "%s\n", line.c_str());
  }

  /// A warning about the run's results or its file: printed with --quiet too.
  void warn(std::string const& line) {
    clear();
    std::fprintf(stderr, "%s\n", line.c_str());
  }

  /// Calls `observer` from status() at most every `interval` seconds of wall time [s] (the
  /// first status() call always reaches it); `start` is when the command started.
  void observe(std::function<void(ProgressReport const&)> observer, double interval,
               std::chrono::steady_clock::time_point start) {
    _observer = std::move(observer);
    _observer_interval = interval;
    _observer_start = start;
  }

  /// The live line; `fraction` in [0, 1] of the current stage for the time estimate (< 0: none).
  /// `strain_y` [1] and `avalanches` (loading only) go to the observer.
  void status(std::string const& stage, std::string const& detail, long long steps, double fraction,
              double strain_y = std::numeric_limits<double>::quiet_NaN(),
              long long avalanches = -1) {
    const auto now = std::chrono::steady_clock::now();
    if (_observer) notify(now, stage, steps, fraction, strain_y, avalanches);
    if (_quiet) return;
    if (_started &&
        now - _last < (_tty ? std::chrono::milliseconds(500) : std::chrono::milliseconds(30000)))
      return;
    _started = true;
    if (stage != _stage) {
      _stage = stage;
      _stage_start = now;
      _stage_fraction = fraction;
      _rate_steps = steps;
      _rate_time = now;
    }
    const double since = std::chrono::duration<double>(now - _rate_time).count();
    if (since > 2.0) { // steps per second over the last few seconds
      _rate = (steps - _rate_steps) / since;
      _rate_steps = steps;
      _rate_time = now;
    }
    std::string eta;
    const double elapsed = std::chrono::duration<double>(now - _stage_start).count();
    if (fraction > _stage_fraction && fraction <= 1.0 && elapsed > 3.0) {
      const double left = elapsed * (1.0 - fraction) / (fraction - _stage_fraction);
      eta = " | left " + clock(left);
    }
    char rate[64];
    std::snprintf(rate, sizeof rate, " | %.0f steps/s", _rate);
    std::string line = "[" + stage + "] " + detail + (_rate > 0 ? rate : "") + eta;
    _last = now;
    if (!_tty) {
      std::fprintf(stderr, "%s\n", line.c_str());
      return;
    }
    if (line.size() < _width) line.append(_width - line.size(), ' ');
    _width = line.size();
    std::fprintf(stderr, "\r%s", line.c_str());
    std::fflush(stderr);
    _drawn = true;
  }

  void clear() {
    if (_drawn) {
      std::fprintf(stderr, "\r%s\r", std::string(_width, ' ').c_str());
      _drawn = false;
    }
  }

  static std::string clock(double seconds) {
    char buffer[32];
    const long s = static_cast<long>(seconds + 0.5);
    if (s >= 3600)
      std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
    else if (s >= 60)
      std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
    else
      std::snprintf(buffer, sizeof buffer, "%lds", s);
    return buffer;
  }

private:
  void notify(std::chrono::steady_clock::time_point now, std::string const& stage, long long steps,
              double fraction, double strain_y, long long avalanches) {
    const double since = std::chrono::duration<double>(now - _observed).count();
    if (_observer_called && since < _observer_interval) return;
    ProgressReport r;
    r.stage = stage;
    r.step = steps;
    r.strain_y = strain_y;
    r.avalanches = avalanches;
    if (_observer_called && stage == _observed_stage && since > 0)
      r.steps_per_second = static_cast<double>(steps - _observed_steps) / since;
    if (fraction >= 0) r.fraction = fraction < 1 ? fraction : 1.0;
    r.elapsed = std::chrono::duration<double>(now - _observer_start).count();
    _observer_called = true;
    _observed = now;
    _observed_stage = stage;
    _observed_steps = steps;
    _observer(r);
  }

  bool _quiet, _tty;
  bool _drawn = false;
  bool _started = false;
  std::size_t _width = 0;
  std::string _stage;
  std::chrono::steady_clock::time_point _last, _stage_start, _rate_time;
  double _stage_fraction = 0, _rate = 0;
  long long _rate_steps = 0;
  std::function<void(ProgressReport const&)> _observer;
  double _observer_interval = 0; ///< [s]
  bool _observer_called = false;
  std::chrono::steady_clock::time_point _observer_start, _observed;
  std::string _observed_stage;
  long long _observed_steps = 0;
};

} // namespace host
} // namespace gavel
