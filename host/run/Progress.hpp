#pragma once
/// \file Progress.hpp
/// The status line of long runs, one format for terminals and logs:
///   [loading] step 120000 | eps_y 0.0012 / 0.0050 | avalanches 3 | 35120 steps/s | left 1m47s
/// (stage, step, the stage's own fields, steps per second, time left). On a terminal (stderr a
/// TTY) it is redrawn in place at most twice a second. Into a log or a pipe (stderr not a TTY:
/// a batch job, `2> run.log`) a line is appended every `log_interval` seconds (30 by default,
/// `gavel run --progress-interval`); each such line has every field: the rate is over the steps
/// since the previous line, and the time left reads `left unknown` until the stage's fraction
/// has moved. Nothing with --quiet. An observer (RunOptions::on_progress, the Python package's
/// progress callback) receives the same state as numbers, --quiet or not.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <unistd.h>

namespace gavel::host {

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
  /// part of the stage done, in [0, 1] (loading: eps_y / the strain this invocation stops at,
  /// --until-strain or loading.until_strain, at most 1); NaN: unknown
  double fraction = std::numeric_limits<double>::quiet_NaN();
  double elapsed = 0.0; ///< wall time since the command started [s]
};

class Progress {
public:
  /// \param log_interval seconds between lines when the output is not a terminal [s], > 0
  /// \param out where the lines go (stderr; a grouped sample's own log, app/Group.hpp)
  explicit Progress(bool quiet, double log_interval = 30.0, std::FILE* out = stderr)
      : _quiet(quiet)
      , _out(out)
      , _tty(isatty(fileno(out)) != 0)
      , _log_interval(log_interval) {}

  /// A message on its own line (stage changes, results), unless quiet.
  void note(const std::string& line) {
    if (_quiet) return;
    clear();
    std::fprintf(_out, "%s\n", line.c_str());
  }

  /// A warning about the run's results or its file: printed with --quiet too.
  void warn(const std::string& line) {
    clear();
    std::fprintf(_out, "%s\n", line.c_str());
  }

  /// Calls `observer` from status() at most every `interval` seconds of wall time [s] (the
  /// first status() call always reaches it); `start` is when the command started.
  void observe(std::function<void(const ProgressReport&)> observer, double interval,
               std::chrono::steady_clock::time_point start) {
    _observer = std::move(observer);
    _observer_interval = interval;
    _observer_start = start;
  }

  /// The live line: `steps` done so far (increasing within a stage), `detail` the stage's own
  /// fields, `fraction` in [0, 1] of the stage done, for the time estimate (< 0: none).
  /// `strain_y` [1] and `avalanches` (loading only) go to the observer.
  void status(const std::string& stage, const std::string& detail, long long steps, double fraction,
              double strain_y = std::numeric_limits<double>::quiet_NaN(),
              long long avalanches = -1) {
    const auto now = std::chrono::steady_clock::now();
    if (_observer) notify(now, stage, steps, fraction, strain_y, avalanches);
    if (_quiet) return;
    if (stage != _stage || !_started) {
      // a new stage: its rate and estimate start from here; a log gets its first line of the
      // stage one interval later, when both can be given
      _started = true;
      _stage = stage;
      _stage_start = _rate_time = now;
      _stage_fraction = fraction;
      _rate_steps = steps;
      _rate = 0;
      _left = -1;
      if (!_tty) {
        _last = now;
        return;
      }
    } else if (now - _last < (_tty ? std::chrono::duration<double>(0.5)
                                   : std::chrono::duration<double>(_log_interval))) {
      return;
    }
    const double since = std::chrono::duration<double>(now - _rate_time).count();
    // a terminal's rate over the last two seconds or more; a log's over the steps since its
    // previous line
    if (since > (_tty ? 2.0 : 0.0)) {
      _rate = (steps - _rate_steps) / since;
      _rate_steps = steps;
      _rate_time = now;
    }
    const double elapsed = std::chrono::duration<double>(now - _stage_start).count();
    if (fraction > _stage_fraction && fraction <= 1.0 && (elapsed > 3.0 || !_tty))
      _left = elapsed * (1.0 - fraction) / (fraction - _stage_fraction);
    const std::string text = line(stage, steps, detail, _rate, _left, !_tty);
    _last = now;
    if (!_tty) {
      std::fprintf(_out, "%s\n", text.c_str());
      std::fflush(_out);
      return;
    }
    std::string padded = text;
    if (padded.size() < _width) padded.append(_width - padded.size(), ' ');
    _width = padded.size();
    std::fprintf(_out, "\r%s", padded.c_str());
    std::fflush(_out);
    _drawn = true;
  }

  void clear() {
    if (_drawn) {
      std::fprintf(_out, "\r%s\r", std::string(_width, ' ').c_str());
      _drawn = false;
    }
  }

  /// The status line's text: "[stage] step N | detail | R steps/s | left T". A rate <= 0 or a
  /// time left < 0 (not known yet) is left out, or, with `every_field`, written as "0 steps/s"
  /// and "left unknown", so that every line of a log has the same fields.
  static std::string line(const std::string& stage, long long steps, const std::string& detail,
                          double rate, double left, bool every_field) {
    std::string text = "[" + stage + "] step " + std::to_string(steps);
    if (!detail.empty()) text += " | " + detail;
    if (rate > 0 || every_field) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, " | %.0f steps/s", rate > 0 ? rate : 0.0);
      text += buffer;
    }
    if (left >= 0)
      text += " | left " + clock(left);
    else if (every_field)
      text += " | left unknown";
    return text;
  }

  /// A duration as "45s", "12m05s" or "3h07m".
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
  void notify(std::chrono::steady_clock::time_point now, const std::string& stage, long long steps,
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

  bool _quiet;
  std::FILE* _out;
  bool _tty;
  double _log_interval; ///< [s]
  bool _drawn = false;
  bool _started = false;
  std::size_t _width = 0;
  std::string _stage;
  std::chrono::steady_clock::time_point _last, _stage_start, _rate_time;
  double _stage_fraction = 0, _rate = 0; ///< [1], [steps/s]
  double _left = -1;                     ///< the last estimate of the stage's time left [s]
  long long _rate_steps = 0;
  std::function<void(const ProgressReport&)> _observer;
  double _observer_interval = 0; ///< [s]
  bool _observer_called = false;
  std::chrono::steady_clock::time_point _observer_start, _observed;
  std::string _observed_stage;
  long long _observed_steps = 0;
};

} // namespace gavel::host
