#pragma once
/// \file EnergyBook.hpp
/// The step's energy book (docs/method.md section 7), defined once for every layer that holds
/// it, so that each layer copies it as a whole:
/// - EnergyLevels, the energies of the state at step n (U, the kinetic energies): set by the
///   controller (kernels/Control.hpp) from the step's tally, held in ControlState, copied to
///   each StepRecord and from there to the host's per-step state (host/run/Rows.hpp: StepState);
/// - Dissipation, the energy the contacts dissipate, by channel: one step's increments in the
///   particle kernel's StepTally, running sums since the reference state in ControlState, their
///   values in StepRecord, StepState and the trace and catalog rows.
/// The boundary work sits beside them: per wall on the device, per axis (W_x, W_y) on the host.
///
/// Adding a dissipation channel: an entry of DissipationChannel and kDissipationNames, its
/// increment in the particle kernel, and its columns `<name>_dissipation` in the time series,
/// the traces and the catalog (core/RunFileSchema.hpp) with their values in the writer's binding
/// (host/run/RowColumns.hpp checks both at compile time); the energy balance and the catalog's
/// total D sum over the channels. Adding a level: a member of EnergyLevels, its formula in
/// controlStep, its column and binding. Either changes the size of the controller and driver
/// state that checkpoints store as raw bytes, so a checkpoint of an earlier build is refused on
/// resume (host/run/Blob.hpp).
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// The energies of the state at step n [J].
struct EnergyLevels {
  double elastic_energy = 0.0;        ///< U^n: ball-ball (i < j) and ball-wall springs [J]
  double kinetic_energy = 0.0;        ///< E_K^{n+1/2} = sum m v^2/2 + I w^2/2, all disks [J]
  double kinetic_energy_gate = 0.0;   ///< the E_K^{n+1/2} the gate compares (network or all) [J]
  double kinetic_energy_onstep = 0.0; ///< E_K^{n+1/2} - (dt/2) sum F_c.v^{n+1/2}: the balance's
                                      ///< on-step E_K [J]
};

/// The channels through which the contacts dissipate energy: the index of Dissipation.
enum DissipationChannel : int {
  kFriction = 0, ///< D_f: Coulomb sliding, and the spring energy released when mu is lowered
  kDamping = 1,  ///< D_d: local damping
  kDissipationChannels = 2
};
/// The channels' names, in channel order: the run-file columns are `<name>_dissipation`.
inline constexpr const char* kDissipationNames[kDissipationChannels] = {"friction", "damping"};

/// Energy dissipated, by channel [J]. Value is double for an increment or a value, or a
/// compensated sum (kernels/Control.hpp: CompensatedSum, with add(double) and value()) for a
/// running sum over many steps.
template <class Value>
struct Dissipation {
  Value channel[kDissipationChannels] = {};

  KOKKOS_INLINE_FUNCTION Value& operator[](int k) { return channel[k]; }
  KOKKOS_INLINE_FUNCTION const Value& operator[](int k) const { return channel[k]; }

  /// Channel by channel: the join of the tally's block sums.
  KOKKOS_INLINE_FUNCTION void operator+=(const Dissipation& o) {
    for (int k = 0; k < kDissipationChannels; ++k) channel[k] += o.channel[k];
  }
  /// The dissipation over an interval: this value less the one at its start.
  KOKKOS_INLINE_FUNCTION Dissipation operator-(const Dissipation& start) const {
    Dissipation d;
    for (int k = 0; k < kDissipationChannels; ++k) d.channel[k] = channel[k] - start.channel[k];
    return d;
  }
  /// D: the channels summed in channel order, D_f + D_d [J].
  KOKKOS_INLINE_FUNCTION Value total() const {
    Value sum = channel[0];
    for (int k = 1; k < kDissipationChannels; ++k) sum += channel[k];
    return sum;
  }
  /// Running sums: adds one step's increments, each into its channel.
  KOKKOS_INLINE_FUNCTION void add(const Dissipation<double>& step) {
    for (int k = 0; k < kDissipationChannels; ++k) channel[k].add(step.channel[k]);
  }
  /// Running sums: their values.
  KOKKOS_INLINE_FUNCTION Dissipation<double> value() const {
    Dissipation<double> d;
    for (int k = 0; k < kDissipationChannels; ++k) d.channel[k] = channel[k].value();
    return d;
  }
};

} // namespace gavel::kernels
