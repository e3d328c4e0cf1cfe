#pragma once
/// \file Progress.hpp
/// A status line for long runs (stage, strain, avalanches, steps per second, time left): on a
/// terminal redrawn in place at most twice a second; into a log (stderr not a terminal) one
/// line every 30 s; nothing with --quiet.
#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace gavel {
namespace host {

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

  /// The live line; `fraction` in [0, 1] of the current stage for the time estimate (< 0: none).
  void status(std::string const& stage, std::string const& detail, long long steps,
              double fraction) {
    if (_quiet) return;
    const auto now = std::chrono::steady_clock::now();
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
  bool _quiet, _tty;
  bool _drawn = false;
  bool _started = false;
  std::size_t _width = 0;
  std::string _stage;
  std::chrono::steady_clock::time_point _last, _stage_start, _rate_time;
  double _stage_fraction = 0, _rate = 0;
  long long _rate_steps = 0;
};

} // namespace host
} // namespace gavel
