#pragma once
/// \file SampleGroup.hpp
/// Several samples in one process, their resident batches advanced by one kernel launch
/// (kernels::ResidentGroup, one team per sample). Each sample runs on its own host thread, and
/// the threads take turns: a thread holds the group's host lock whenever it runs host code
/// (Kokkos calls, HDF5 calls, the driver), so that the process behaves as one thread to Kokkos
/// and HDF5, neither of which is thread-safe in this stack. A thread gives the lock up only
/// while it waits for a group launch:
///
///   System::advance of sample k -> SampleGroup::launch(its ResidentStep)
///     the batch is kept; if every live sample has one kept, this thread launches them all in
///     one ResidentGroup and fences, else it waits (lock released) until another thread has
///   -> back in System::advance with the batch done, as after ResidentStep::launch
///
/// A launch lasts as long as its longest batch, and a sample whose batch has ended waits for
/// it. The preparation advances in short batches (preparation.growth_interval steps, 10 by
/// default, in the radius inflation; 100 in the equilibration), the loading in batches of up to
/// a time-series interval, so a preparing sample beside loading ones would get one short batch
/// per long one. A preparing sample therefore paces the group (System::setGroupPace): a launch
/// that holds its batch runs every batch for at most as many steps as the shortest pacing
/// batch. A cut batch is continued by the next launch (System::advance goes on until its steps
/// are done), so the bits are those of the sample run alone. The loading does not pace: its
/// batches end on the same time-series steps in every sample, and a cut at another sample's
/// gate transition would shorten every launch after it.
///
/// A sample that ends (done, stopped, failed) leaves the group; the others go on without it.
///
/// Kokkos 3.x's OpenMP backend keeps its instance in a thread-local pointer
/// (Kokkos::Impl::t_openmp_instance) that only the thread which initialised Kokkos has, and
/// every host View is initialised on that backend when it is compiled in. A sample thread
/// therefore takes the initialising thread's pointer while it is a member (enter() to leave()).
/// The host lock makes this safe: one thread at a time uses the instance, as one thread would.
/// The hand-over is compiled for Kokkos 3 only: the headers of Kokkos 5.2.2, which the sources
/// are checked against, have no such pointer, and grouped OpenMP samples are tested on 3.4.01
/// only.
#include "core/Error.hpp"
#include "kernels/ResidentStep.hpp"
#include <Kokkos_Core.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

namespace gavel::host {

class SampleGroup {
public:
  /// A group of `samples` threads (each joins by existing: it counts as live until leave()).
  explicit SampleGroup(int samples)
      : _live(samples) {
#if defined(KOKKOS_ENABLE_OPENMP) && KOKKOS_VERSION < 40000
    _openmp_instance = Kokkos::Impl::t_openmp_instance; // this thread initialised Kokkos
#endif
    if (samples < 1)
      throw Error("gavel::SampleGroup: a group needs at least one sample, got " +
                  std::to_string(samples));
    if (s_active) throw Error("gavel::SampleGroup: a process runs one group at a time");
    s_active = this;
  }
  ~SampleGroup() {
    s_active = nullptr;
  }
  SampleGroup(const SampleGroup&) = delete;
  SampleGroup& operator=(const SampleGroup&) = delete;

  /// The process's group, or nullptr when none runs.
  static SampleGroup* active() {
    return s_active;
  }

  /// The lock every sample thread holds while it runs host code.
  std::mutex& hostLock() {
    return _lock;
  }

  /// Called by a sample thread, holding `held` (a lock on hostLock()), before it runs: the
  /// lock that launch() releases while this thread waits.
  static void enter(std::unique_lock<std::mutex>& held) {
    t_held = &held;
#if defined(KOKKOS_ENABLE_OPENMP) && KOKKOS_VERSION < 40000
    Kokkos::Impl::t_openmp_instance = s_active->_openmp_instance;
#endif
  }

  /// The sample of this thread has ended: it leaves the group (the caller holds the host lock).
  /// If every remaining sample waits with a batch, they are launched now.
  void leave() {
    --_live;
    if (_live > 0 && _pending && _pending->size() == static_cast<std::size_t>(_live)) fire();
    if (t_held != nullptr) {
      t_held = nullptr;
#if defined(KOKKOS_ENABLE_OPENMP) && KOKKOS_VERSION < 40000
      if (std::this_thread::get_id() != _initialising) Kokkos::Impl::t_openmp_instance = nullptr;
#endif
    }
  }

  /// Whether this thread is a sample of the group (entered and not left).
  static bool member() {
    return s_active != nullptr && t_held != nullptr;
  }

  /// The parts of a grouped sample's host work between two of its batches that System::advance
  /// and the loading driver time (all of them run under the host lock, one sample at a time).
  enum Phase : int {
    kControlUp,         ///< the controller state to the device, the batch's functors made
    kControlDown,       ///< the controller state back, fenced
    kHistorySync,       ///< the rows' tangential forces to the pair slots (a kernel)
    kRecordsCopy,       ///< the batch's step records to the host
    kRecordsProcessing, ///< the records through the driver's sink (catalog, time series, traces)
    kObservables,       ///< the observables of a time-series row or a gate transition (a reduction)
    kRebuild,           ///< a neighbour rebuild, after a batch that stopped for one
    kPhases
  };
  static constexpr const char* phaseName(int phase) {
    constexpr const char* names[kPhases] = {
        "control up",         "control down", "history sync",     "records copy",
        "records processing", "observables",  "neighbour rebuild"};
    return names[phase];
  }
  /// Adds `seconds` of `phase` (the caller holds the host lock); no effect outside a group.
  static void addHostSeconds(Phase phase, double seconds) {
    if (member()) s_active->_phase_seconds[phase] += seconds;
  }
  /// The seconds of `phase`, summed over the samples [s].
  double hostSeconds(int phase) const {
    return _phase_seconds[phase];
  }

  /// Runs `step` as part of the next group launch: returns once that launch is done (the
  /// caller holds the host lock; it is released while the thread waits). A pacing step (see
  /// the file comment) caps every batch of that launch at its own length; the caller's
  /// controller then shows fewer steps done than `step.batch`.
  template <class ExecSpace, class MemorySpace>
  void launch(const kernels::ResidentStep<ExecSpace, MemorySpace>& step, const ExecSpace& space,
              bool paces = false) {
    using P = Pending<ExecSpace, MemorySpace>;
    if (!_pending) _pending = std::make_unique<P>(space);
    auto* pending = dynamic_cast<P*>(_pending.get());
    if (!pending)
      throw Error(std::string("gavel run --group: the samples of a group must run on one "
                              "backend; this one runs on ") +
                  ExecSpace::name());
    pending->steps.push_back(step);
    if (paces && (_pending->cap == 0 || step.batch < _pending->cap)) _pending->cap = step.batch;
    const std::uint64_t generation = _generation;
    if (pending->steps.size() == static_cast<std::size_t>(_live)) {
      fire();
    } else {
      _wake.wait(*t_held, [&]() { return _generation != generation; });
    }
    if (!_failure.empty()) throw Error(_failure);
  }

  /// Group launches so far, and the batches they ran (sum over the launches of their samples).
  std::int64_t launches() const {
    return _launches;
  }
  std::int64_t batches() const {
    return _batches;
  }
  /// Batches that a pacing sample's shorter batch cut (counted in batches()).
  std::int64_t cut() const {
    return _cut;
  }
  /// Wall time inside the group launches (copy of the functors, kernel, fence), and since the
  /// group was made [s]: the rest is the samples' host work, one sample at a time, and the
  /// waits for the last sample of a launch.
  double launchSeconds() const {
    return _launch_seconds;
  }
  double seconds() const {
    return std::chrono::duration<double>(Clock::now() - _made).count();
  }
  /// From the start of the first group launch to the end of the last [s] (0 before one): the
  /// steady part of a run, without the samples' start (resume, preparation) before the first
  /// and their end (final checkpoints) after the last, which take turns under the host lock.
  double launchSpanSeconds() const {
    return _launches > 0 ? std::chrono::duration<double>(_last_end - _first_begin).count() : 0.0;
  }

private:
  struct PendingBase {
    virtual ~PendingBase() = default;
    virtual std::size_t size() const = 0;
    /// One launch of every kept batch, each at most `cap` steps when cap > 0, fenced; then
    /// none is kept. Returns the batches that the cap shortened.
    virtual std::int64_t run() = 0;
    std::int64_t cap = 0; ///< the shortest pacing batch of the kept ones (0: none) [steps]
  };

  template <class ExecSpace, class MemorySpace>
  struct Pending final : PendingBase {
    using Step = kernels::ResidentStep<ExecSpace, MemorySpace>;
    explicit Pending(const ExecSpace& s)
        : space(s) {}
    std::size_t size() const override { return steps.size(); }
    std::int64_t run() override {
      std::int64_t shortened = 0;
      if (cap > 0)
        for (Step& s : steps)
          if (s.batch > cap) {
            s.batch = cap;
            ++shortened;
          }
      cap = 0;
      kernels::ResidentGroup<ExecSpace, MemorySpace> group;
      group.samples = static_cast<int>(steps.size());
      if constexpr (Step::host_memory) {
        group.steps = steps.data();
        group.launch(space);
      } else {
        // the functors' bytes, as Kokkos copies a functor to the device for a launch: their
        // Views' trackers are never used on the device, and the originals outlive the launch
        const std::size_t bytes = steps.size() * sizeof(Step);
        if (device.extent(0) < bytes)
          device = Kokkos::View<unsigned char*, MemorySpace>(
              Kokkos::view_alloc(Kokkos::WithoutInitializing, "gavel::SampleGroup::steps"), bytes);
        Kokkos::View<const unsigned char*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged> host(
            reinterpret_cast<const unsigned char*>(steps.data()), bytes);
        Kokkos::deep_copy(space, Kokkos::subview(device, std::make_pair<std::size_t>(0, bytes)),
                          host);
        group.steps = reinterpret_cast<const Step*>(device.data());
        group.launch(space);
      }
      space.fence();
      steps.clear();
      return shortened;
    }
    ExecSpace space;
    std::vector<Step> steps;
    Kokkos::View<unsigned char*, MemorySpace> device;
  };

  void fire() {
    const std::size_t samples = _pending->size();
    const auto begin = Clock::now();
    try {
      _cut += _pending->run();
    } catch (const std::exception& e) {
      _failure = std::string("gavel run --group: a group launch failed: ") + e.what();
    }
    const auto end = Clock::now();
    _launch_seconds += std::chrono::duration<double>(end - begin).count();
    if (_launches == 0) _first_begin = begin;
    _last_end = end;
    ++_launches;
    _batches += static_cast<std::int64_t>(samples);
    ++_generation;
    _wake.notify_all();
  }

  using Clock = std::chrono::steady_clock;
  inline static SampleGroup* s_active = nullptr;
  inline static thread_local std::unique_lock<std::mutex>* t_held = nullptr;
  std::mutex _lock;
  std::condition_variable _wake;
  int _live; ///< samples that have not left
  std::unique_ptr<PendingBase> _pending;
  std::uint64_t _generation = 0; ///< launches done, for the waiters
  std::string _failure;          ///< a launch's error, thrown in every sample that waited for it
  std::int64_t _launches = 0, _batches = 0, _cut = 0;
  double _launch_seconds = 0.0;        ///< in fire()'s launches [s]
  double _phase_seconds[kPhases] = {}; ///< host work between batches, by phase [s]
  Clock::time_point _made = Clock::now();
  Clock::time_point _first_begin, _last_end; ///< of the first and of the last launch
  std::thread::id _initialising = std::this_thread::get_id();
#if defined(KOKKOS_ENABLE_OPENMP) && KOKKOS_VERSION < 40000
  Kokkos::Impl::OpenMPExec* _openmp_instance = nullptr;
#endif
};

} // namespace gavel::host
