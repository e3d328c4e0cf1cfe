#pragma once
/// \file Calibration.hpp
/// The search for the compaction friction mu_comp whose preparation reaches the target porosity
/// (docs/method.md section 5.4). Pure arithmetic on the trials' porosities: the preparation runs
/// each trial, this class says which mu_comp to try next and why the search ended.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace gavel::host {

/// The porosity of a prepared sample grows with the compaction friction (rough disks jam
/// looser), so the search brackets the target and closes in on it:
/// - until a trial is too loose (porosity above the target), mu_comp doubles from
///   `start` (from 0 the next guess is 0.3);
/// - with a too dense and a too loose trial, the secant between them, kept inside the inner
///   80 % of the bracket [lo, hi];
/// - with only the upper end tried (the first trial already too loose), bisection of [0, hi].
/// The search converges when a trial lies within `tolerance` of the target; it ends without a
/// match when even frictionless compaction (mu_comp = 0) is too loose, or after `iterations`
/// trials.
class FrictionCalibration {
public:
  enum class Outcome {
    Searching,      ///< friction() is the next trial
    Converged,      ///< the last trial is within the tolerance
    TooLooseAtZero, ///< mu_comp = 0 gave a porosity above the target: the target is unreachable
    Exhausted       ///< `iterations` trials without a match
  };

  /// target, tolerance: porosity [1]; start: the first mu_comp [1]; iterations >= 1 trials.
  FrictionCalibration(double target, double tolerance, double start, int iterations)
      : _target(target)
      , _tolerance(tolerance)
      , _iterations(iterations)
      , _mu(start)
      , _outcome(iterations > 0 ? Outcome::Searching : Outcome::Exhausted) {}

  bool searching() const { return _outcome == Outcome::Searching; }
  /// The mu_comp of the next trial (of the last one once the search has ended) [1].
  double friction() const { return _mu; }
  Outcome outcome() const { return _outcome; }
  int trials() const { return _trials; }
  /// The bracket [lo, hi] of mu_comp: lo too dense (or 0 untried), hi too loose (-1: none yet).
  double lower() const { return _lo; }
  double upper() const { return _hi; }

  /// Takes the porosity [1] that the trial at friction() gave and chooses the next mu_comp.
  void record(double porosity) {
    if (!searching()) return;
    ++_trials;
    _last_porosity = porosity;
    const double error = porosity - _target;
    if (std::fabs(error) <= _tolerance) {
      _outcome = Outcome::Converged;
      return;
    }
    if (error < 0) { // too dense: more friction
      _lo = _mu;
      _phi_lo = porosity;
    } else {
      _hi = _mu;
      _phi_hi = porosity;
    }
    if (error > 0 && _mu == 0.0) { // even frictionless compaction is too loose
      _outcome = Outcome::TooLooseAtZero;
      return;
    }
    if (_trials >= _iterations) {
      _outcome = Outcome::Exhausted;
      return;
    }
    if (_hi < 0)
      _mu = (_mu == 0.0) ? 0.3 : 2.0 * _mu;     // no upper bracket yet
    else if (_phi_lo >= 0 && _phi_hi > _phi_lo) // secant inside the bracket, kept inside
      _mu = std::min(std::max(_lo + (_target - _phi_lo) / (_phi_hi - _phi_lo) * (_hi - _lo),
                              _lo + 0.1 * (_hi - _lo)),
                     _hi - 0.1 * (_hi - _lo));
    else
      _mu = 0.5 * (_lo + _hi);
  }

  /// Empty while searching or after convergence; otherwise why no trial matched the target,
  /// naming the keys to change.
  std::string failure() const {
    std::ostringstream msg;
    msg.precision(6);
    switch (_outcome) {
    case Outcome::Searching:
    case Outcome::Converged:
      return "";
    case Outcome::TooLooseAtZero:
      msg << "sample.porosity = " << _target << " is below the porosity reachable by compaction: "
          << "frictionless compaction (mu_comp = 0) already gives " << _last_porosity
          << "; expected a target >= " << _last_porosity - _tolerance
          << " (or more preparation.taps to densify)";
      return msg.str();
    case Outcome::Exhausted:
      msg << "no compaction friction within preparation.calibration_iterations = " << _iterations
          << " trials gave sample.porosity = " << _target << " +- " << _tolerance << ": ";
      if (_hi < 0)
        msg << "every trial was too dense, the largest mu_comp = " << _lo << " gave porosity "
            << _phi_lo << " (the target may lie above the reachable range)";
      else if (_phi_lo < 0)
        msg << "every trial was too loose, the smallest mu_comp = " << _hi << " gave porosity "
            << _phi_hi << " (the target may lie below the reachable range)";
      else
        msg << "the target lies between mu_comp = " << _lo << " (porosity " << _phi_lo << ") and "
            << _hi << " (porosity " << _phi_hi << ")";
      return msg.str();
    }
    return "";
  }

private:
  double _target, _tolerance;
  int _iterations;
  double _mu;
  Outcome _outcome;
  int _trials = 0;
  double _lo = 0.0, _hi = -1.0, _phi_lo = -1.0, _phi_hi = -1.0;
  double _last_porosity = 0.0;
};

} // namespace gavel::host
