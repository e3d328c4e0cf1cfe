#pragma once
/// \file SystemState.hpp
/// The checkpoint codec of a System: SystemState holds, on the host, everything the System
/// needs to continue bitwise as if never stopped; captureArrays and restoreArrays copy its
/// arrays and controller from and to a DeviceState (the run file writes SystemState to
/// /checkpoint, host/run/RunFile.cpp; host/run/Checkpoint.cpp reads it back).
#include "core/Error.hpp"
#include "host/DeviceState.hpp"
#include "host/HostTransfer.hpp"
#include "kernels/Control.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepKernel.hpp"
#include <Kokkos_Core.hpp>
#include <cstddef>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

namespace gavel::host {

/// Everything a System needs to continue bitwise as if never stopped: particle arrays in memory
/// order, neighbour rows with their tangential history, the controller state, the parameters
/// that change during a run. Written to /checkpoint by the run file.
struct SystemState {
  HostParticles particles;                      ///< memory order, with forces
  std::vector<double> reference_x, reference_y; ///< positions at the last build [m]
  std::vector<double> reference_radius;         ///< [m]
  int capacity = 0;                             ///< slots per neighbour row
  std::vector<int> neighbor_count;              ///< per particle
  std::vector<int> neighbor_partner;            ///< n x capacity, row-major (local indices)
  std::vector<int> neighbor_partner_id;         ///< n x capacity, row-major (global IDs)
  std::vector<double> tangential_force;         ///< n x capacity, row-major [N]
  kernels::ControlState control;                ///< controller, walls, accumulators
  double friction = 0.0;                        ///< current mu [1]
  kernels::DampingParameters damping;           ///< current local damping
  double mean_diameter = 0.0;                   ///< <d> [m]
  std::int64_t rebuilds = 0;
};

/// The device arrays a checkpoint holds and where SystemState keeps them (HostTransfer.hpp);
/// `State` is SystemState, or SystemState const for copies to the device.
template <class ExecSpace, class State>
auto checkpointFields(const DeviceState<ExecSpace>& d, State& s) {
  const auto& p = d.particles;
  const auto& l = d.list;
  return std::tuple_cat(particleFields(p, s.particles),
                        std::make_tuple(columns(p.reference_position, s.reference_x, s.reference_y),
                                        columns(p.reference_radius, s.reference_radius),
                                        columns(l.count, s.neighbor_count),
                                        rows(l.partner, s.neighbor_partner),
                                        rows(l.partner_id, s.neighbor_partner_id),
                                        rows(l.tangential_force, s.tangential_force)));
}

/// Fills the arrays, the row capacity and the controller of `s` from `d` (as last synchronised
/// to the host); the System adds its own scalars.
template <class ExecSpace>
void captureArrays(const DeviceState<ExecSpace>& d, SystemState& s) {
  copyToHost(checkpointFields(d, s));
  s.capacity = d.list.capacity;
  s.control = d.control_host();
}

/// Checks `s` against the size of `d`, allocates the neighbour rows at the checkpoint's
/// capacity and copies the arrays to `d`, and the controller to its host copy (pushed by the
/// caller). Nothing is rebuilt.
template <class ExecSpace>
void restoreArrays(const SystemState& s, DeviceState<ExecSpace>& d) {
  const int n = d.size();
  if (static_cast<int>(s.particles.size()) != n || static_cast<int>(s.neighbor_count.size()) != n ||
      s.capacity < 1 || s.neighbor_partner.size() != static_cast<std::size_t>(n) * s.capacity)
    throw Error("gavel::System: checkpoint holds " + std::to_string(s.particles.size()) +
                " particles and " + std::to_string(s.neighbor_count.size()) +
                " neighbour rows, expected " + std::to_string(n));
  d.list.allocate(n, s.capacity);
  copyToDevice(checkpointFields(d, s));
  d.control_host() = s.control;
}

} // namespace gavel::host
