#pragma once
/// \file DeviceState.hpp
/// The device state of one System: the particle arrays, the cell and neighbour lists, the pair
/// pass's results, the fused-step plan, the controller and the per-step records, all in the
/// system's memory space, and the list of particle arrays that HostParticles mirrors.
#include "core/Error.hpp"
#include "host/HostTransfer.hpp"
#include "kernels/Control.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepKernel.hpp"
#include "kernels/Wavefront.hpp"
#include <Kokkos_Core.hpp>
#include <climits>
#include <cstddef>
#include <string>
#include <tuple>
#include <vector>

namespace gavel::host {

/// Particle data on the host, in any order; `id` is the global ID.
struct HostParticles {
  std::vector<double> x, y;    ///< [m]
  std::vector<double> vx, vy;  ///< [m/s]
  std::vector<double> omega;   ///< [rad/s]
  std::vector<double> radius;  ///< [m]
  std::vector<double> mass;    ///< [kg]
  std::vector<double> inertia; ///< [kg m^2]
  std::vector<double> fx, fy;  ///< last computed contact + wall force [N]
  std::vector<double> torque;  ///< [N m]
  std::vector<int> id;
  std::size_t size() const { return radius.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &mass, &inertia, &fx, &fy, &torque})
      v->assign(n, 0.0);
    id.assign(n, 0);
  }
};

/// The particle arrays and the HostParticles vectors that mirror them (HostTransfer.hpp);
/// `Host` is HostParticles, or HostParticles const for copies to the device.
template <class MemorySpace, class Host>
auto particleFields(const kernels::ParticleState<MemorySpace>& p, Host& h) {
  return std::make_tuple(columns(p.position, h.x, h.y), columns(p.velocity, h.vx, h.vy),
                         columns(p.angular_velocity, h.omega), columns(p.radius, h.radius),
                         columns(p.mass, h.mass), columns(p.inertia, h.inertia),
                         columns(p.id, h.id), columns(p.force, h.fx, h.fy),
                         columns(p.torque, h.torque));
}

/// Everything a System on `ExecSpace` keeps in its memory space. The System orders the kernels over
/// it; the checkpoint (SystemState.hpp) copies the part that a continuation needs.
template <class ExecSpace>
struct DeviceState {
  using memory_space = typename ExecSpace::memory_space;
  using MemorySpace = memory_space;
  using Launch = kernels::StepLaunch<ExecSpace>;
  using ControlView = Kokkos::View<kernels::ControlState, MemorySpace>;
  using RecordView = Kokkos::View<kernels::StepRecord*, MemorySpace>;

  kernels::ParticleState<MemorySpace> particles;
  /// the reorder's target, swapped in; its x, v, w are the row step's second buffers
  kernels::ParticleState<MemorySpace> scratch;
  kernels::CellList<MemorySpace> cells;
  kernels::NeighborList<MemorySpace> list;
  kernels::NeighborList<MemorySpace> old_list;   ///< the rows before a rebuild (history)
  kernels::PairResults<MemorySpace> pair_result; ///< what the pair pass leaves for the particles
  kernels::WavefrontPlan<MemorySpace> plan;      ///< the fused step's layout (host backends)
  Kokkos::View<int*, MemorySpace> old_index;     ///< index before the last reorder, per particle
  ControlView control;
  typename ControlView::host_mirror_type control_host; ///< as last synchronised
  Kokkos::View<int*, MemorySpace> errors; ///< smallest failing ID per kernels::StepErrorKind
  Kokkos::View<kernels::StepTally*, MemorySpace> block_tally; ///< per particle block
  RecordView records;                                         ///< one per step of a batch
  typename RecordView::host_mirror_type records_host;
  int blocks = 0; ///< particle blocks of Launch::block_size [1]

  DeviceState() = default;

  /// Arrays for n particles and batches of `batch_steps` steps; errors cleared.
  DeviceState(int n, int batch_steps) {
    particles.allocate(n);
    scratch.allocate(n);
    old_index = Kokkos::View<int*, MemorySpace>("gavel::System::old_index", n);
    control = ControlView("gavel::System::control");
    control_host = Kokkos::create_mirror_view(control);
    errors = Kokkos::View<int*, MemorySpace>("gavel::System::errors", kernels::kErrorKinds);
    Kokkos::deep_copy(errors, INT_MAX);
    blocks = (n + Launch::block_size - 1) / Launch::block_size;
    block_tally =
        Kokkos::View<kernels::StepTally*, MemorySpace>("gavel::System::block_tally", blocks);
    resizeRecords(batch_steps);
  }

  int size() const { return particles.size(); }

  void resizeRecords(int steps) {
    if (steps < 1)
      throw Error("gavel::System: batch_steps must be >= 1, got " + std::to_string(steps));
    records = RecordView("gavel::System::records", steps);
    records_host = Kokkos::create_mirror_view(records);
  }

  /// The particle arrays, in memory order.
  HostParticles hostParticles() const {
    HostParticles p;
    copyToHost(particleFields(particles, p));
    return p;
  }

  /// Writes every particle array (p holds all of them, in memory order).
  void setParticles(const HostParticles& p) { copyToDevice(particleFields(particles, p)); }
};

} // namespace gavel::host
