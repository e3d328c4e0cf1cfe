#pragma once
/// \file NeighborList.hpp
/// Cell list and full Verlet list with skin and size-aware cutoff (docs/method.md section 10).
///
/// - Cell (bin) list: uniform grid with cell size >= 2 r_max + s; particles counted into cells,
///   then each cell sorted by global ID, so the binning is deterministic although it uses atomics.
/// - Verlet list: full rows (each pair appears in both rows), pair (i, j) listed iff
///   |x_i - x_j| < r_i + r_j + s; rows sorted by partner global ID, so the order in which a
///   particle sums its contact forces does not depend on memory order or on the build.
/// - Tangential history: one F_t per row slot, in the canonical frame of the pair (lower ID first),
///   so both copies of a contact hold bitwise the same value. At a rebuild the new row of a
///   particle looks each partner up by ID in its old row (docs/method.md section 10.3). Between
///   rebuilds the step keeps the history in the half list and writes it back to the slots after
///   each batch (syncSlotHistory); the row step (RowPass.hpp) keeps it in the slots, and the
///   half list's copy is reloaded after each batch (loadPairHistory).
/// - Half list: each pair once (lower ID first) with the slot of each row that holds it, so the
///   step evaluates a contact once and both particles read the result (StepKernel.hpp).
/// - Capacity: rows have a fixed number of slots; a row that needs more sets the returned count
///   above capacity and the host grows the arrays and builds again.
#include "kernels/Math.hpp"
#include "kernels/ParticleState.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// The listing predicate, shared by the kernels and the brute-force oracle of the tests.
KOKKOS_INLINE_FUNCTION bool withinCutoff(double dx, double dy, double ri, double rj, double skin) {
  const double cutoff = ri + rj + skin;
  return dx * dx + dy * dy < cutoff * cutoff;
}

/// A uniform grid covering the box (plus one cell of margin on each side).
struct CellGrid {
  double origin_x = 0.0;  ///< lower-left corner [m]
  double origin_y = 0.0;  ///< [m]
  double cell_size = 1.0; ///< edge of a square cell [m]
  int nx = 1;             ///< cells along x
  int ny = 1;             ///< cells along y

  int cellCount() const { return nx * ny; }

  KOKKOS_INLINE_FUNCTION int cellX(double x) const {
    int c = static_cast<int>((x - origin_x) / cell_size);
    return c < 0 ? 0 : (c >= nx ? nx - 1 : c);
  }
  KOKKOS_INLINE_FUNCTION int cellY(double y) const {
    int c = static_cast<int>((y - origin_y) / cell_size);
    return c < 0 ? 0 : (c >= ny ? ny - 1 : c);
  }
  KOKKOS_INLINE_FUNCTION int cellOf(double x, double y) const { return cellY(y) * nx + cellX(x); }

  /// Grid over [x_lo, x_hi] x [y_lo, y_hi] with cells no smaller than min_cell_size.
  static CellGrid cover(double x_lo, double x_hi, double y_lo, double y_hi, double min_cell_size) {
    CellGrid g;
    g.cell_size = min_cell_size;
    g.origin_x = x_lo - min_cell_size;
    g.origin_y = y_lo - min_cell_size;
    g.nx = static_cast<int>((x_hi - x_lo) / min_cell_size) + 3;
    g.ny = static_cast<int>((y_hi - y_lo) / min_cell_size) + 3;
    return g;
  }
};

template <class MemorySpace>
struct CellList {
  Kokkos::View<int*, MemorySpace> cell_count; ///< particles per cell
  Kokkos::View<int*, MemorySpace>
      cell_start; ///< first slot of each cell in cell_particles (ncells + 1)
  Kokkos::View<int*, MemorySpace> cell_particles; ///< particle indices, sorted by (cell, global ID)
  Kokkos::View<int*, MemorySpace> cell_of;        ///< cell of each particle
  CellGrid grid;
};

template <class MemorySpace>
struct NeighborList {
  Kokkos::View<int*, MemorySpace> count;                ///< listed partners of each particle
  Kokkos::View<int**, MemorySpace> partner;             ///< local index of each partner
  Kokkos::View<int**, MemorySpace> partner_id;          ///< global ID of each partner (row-sorted)
  Kokkos::View<double**, MemorySpace> tangential_force; ///< F_t history per slot [N]
  int capacity = 0;                                     ///< slots per row
  double skin = 0.0;                                    ///< s [m]

  // The half list (buildPairList): every listed pair once, in its canonical frame (a = lower
  // global ID), in the order of the rows of the a's. Rows are sorted by partner ID, so the slots
  // of i whose partner has the higher ID form the tail of the row, from split(i) on. Between
  // rebuilds the step keeps F_t in pair_tangential (compact, read in order); the slot copies in
  // tangential_force are written from it by syncSlotHistory and read back by loadPairHistory.
  Kokkos::View<int*, MemorySpace> split;           ///< first slot of row i with partner ID > id(i)
  Kokkos::View<int*, MemorySpace> pair_start;      ///< first pair of particle i as a (n + 1)
  Kokkos::View<int* [2], MemorySpace> pair;        ///< a, b (local indices)
  Kokkos::View<int*, MemorySpace> pair_slot;       ///< slot of b in a's row
  Kokkos::View<int* [2], MemorySpace> pair_target; ///< compact slots of the pair in a's, b's row
  Kokkos::View<double*, MemorySpace> pair_tangential; ///< F_t of each pair, on a along t [N]
  Kokkos::View<int*, MemorySpace> row_start; ///< compact rows: slots of i from row_start(i)
  Kokkos::View<int*, MemorySpace> slot_pair; ///< pair of every slot, compact rows
  int pairs = 0;                             ///< pairs in the half list

  void allocate(int n, int slots) {
    capacity = slots;
    count = Kokkos::View<int*, MemorySpace>("gavel::NeighborList::count", n);
    partner = Kokkos::View<int**, MemorySpace>("gavel::NeighborList::partner", n, slots);
    partner_id = Kokkos::View<int**, MemorySpace>("gavel::NeighborList::partner_id", n, slots);
    tangential_force =
        Kokkos::View<double**, MemorySpace>("gavel::NeighborList::tangential_force", n, slots);
    split = Kokkos::View<int*, MemorySpace>("gavel::NeighborList::split", n);
    pair_start = Kokkos::View<int*, MemorySpace>("gavel::NeighborList::pair_start", n + 1);
    row_start = Kokkos::View<int*, MemorySpace>("gavel::NeighborList::row_start", n + 1);
    pairs = 0;
  }
  int size() const { return static_cast<int>(count.extent(0)); }
};

/// Bins the particles into the grid: counts, prefix sum, fill, then sorts each cell by ID.
template <class ExecSpace, class MemorySpace>
void buildCellList(const ExecSpace& space, const ParticleState<MemorySpace>& particles,
                   const CellGrid& grid, CellList<MemorySpace>& cells) {
  const int n = particles.size();
  const int ncells = grid.cellCount();
  cells.grid = grid;
  if (static_cast<int>(cells.cell_count.extent(0)) != ncells) {
    cells.cell_count = Kokkos::View<int*, MemorySpace>("gavel::CellList::cell_count", ncells);
    cells.cell_start = Kokkos::View<int*, MemorySpace>("gavel::CellList::cell_start", ncells + 1);
  } else {
    Kokkos::deep_copy(space, cells.cell_count, 0);
  }
  if (static_cast<int>(cells.cell_of.extent(0)) != n) {
    cells.cell_of = Kokkos::View<int*, MemorySpace>("gavel::CellList::cell_of", n);
    cells.cell_particles = Kokkos::View<int*, MemorySpace>("gavel::CellList::cell_particles", n);
  }
  auto position = particles.position;
  auto cell_of = cells.cell_of;
  auto cell_count = cells.cell_count;
  auto cell_start = cells.cell_start;
  auto cell_particles = cells.cell_particles;
  Kokkos::parallel_for(
      "gavel::CellList::count", Kokkos::RangePolicy<ExecSpace>(space, 0, n), KOKKOS_LAMBDA(int i) {
        const int c = grid.cellOf(position(i, 0), position(i, 1));
        cell_of(i) = c;
        // atomic_add, not atomic_increment: the latter is gone in Kokkos 5 (both exist in 3.4)
        Kokkos::atomic_add(&cell_count(c), 1);
      });
  Kokkos::parallel_scan(
      "gavel::CellList::offsets", Kokkos::RangePolicy<ExecSpace>(space, 0, ncells),
      KOKKOS_LAMBDA(int c, int& partial, bool final) {
        if (final) cell_start(c) = partial;
        partial += cell_count(c);
        if (final && c == ncells - 1) cell_start(ncells) = partial;
      });
  Kokkos::deep_copy(space, cell_count, 0); // reused as fill cursor
  Kokkos::parallel_for(
      "gavel::CellList::fill", Kokkos::RangePolicy<ExecSpace>(space, 0, n), KOKKOS_LAMBDA(int i) {
        const int c = cell_of(i);
        const int slot = Kokkos::atomic_fetch_add(&cell_count(c), 1);
        cell_particles(cell_start(c) + slot) = i;
      });
  auto id = particles.id;
  Kokkos::parallel_for(
      "gavel::CellList::sort", Kokkos::RangePolicy<ExecSpace>(space, 0, ncells),
      KOKKOS_LAMBDA(int c) {
        const int begin = cell_start(c), end = cell_start(c + 1);
        for (int a = begin + 1; a < end; ++a) { // insertion sort by global ID: cells hold a few
          const int p = cell_particles(a);
          const int key = id(p);
          int b = a - 1;
          while (b >= begin && id(cell_particles(b)) > key) {
            cell_particles(b + 1) = cell_particles(b);
            --b;
          }
          cell_particles(b + 1) = p;
        }
      });
}

/// Builds full rows sorted by partner ID (history not touched). Returns the largest row length
/// needed; when it exceeds list.capacity the rows are incomplete and the host must grow and
/// build again. The return value is read on the host, hence the implicit fence.
template <class ExecSpace, class MemorySpace>
int buildVerletRows(const ExecSpace& space, const ParticleState<MemorySpace>& particles,
                    const CellList<MemorySpace>& cells, NeighborList<MemorySpace>& list) {
  const int n = particles.size();
  const int capacity = list.capacity;
  const double skin = list.skin;
  const CellGrid grid = cells.grid;
  auto position = particles.position;
  auto radius = particles.radius;
  auto id = particles.id;
  auto cell_start = cells.cell_start;
  auto cell_particles = cells.cell_particles;
  auto count = list.count;
  auto partner = list.partner;
  auto partner_id = list.partner_id;
  int needed = 0;
  Kokkos::parallel_reduce(
      "gavel::NeighborList::build", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i, int& longest) {
        const double xi = position(i, 0), yi = position(i, 1), ri = radius(i);
        const int cx = grid.cellX(xi), cy = grid.cellY(yi);
        int m = 0;
        for (int gy = cy - 1; gy <= cy + 1; ++gy) {
          if (gy < 0 || gy >= grid.ny) continue;
          for (int gx = cx - 1; gx <= cx + 1; ++gx) {
            if (gx < 0 || gx >= grid.nx) continue;
            const int c = gy * grid.nx + gx;
            for (int a = cell_start(c); a < cell_start(c + 1); ++a) {
              const int j = cell_particles(a);
              if (j == i) continue;
              if (!withinCutoff(position(j, 0) - xi, position(j, 1) - yi, ri, radius(j), skin))
                continue;
              if (m < capacity) { // insert keeping the row sorted by partner ID
                const int key = id(j);
                int b = m - 1;
                while (b >= 0 && partner_id(i, b) > key) {
                  partner_id(i, b + 1) = partner_id(i, b);
                  partner(i, b + 1) = partner(i, b);
                  --b;
                }
                partner_id(i, b + 1) = key;
                partner(i, b + 1) = j;
              }
              ++m;
            }
          }
        }
        count(i) = m < capacity ? m : capacity;
        if (m > longest) longest = m;
      },
      Kokkos::Max<int>(needed));
  return needed;
}

/// The first slot in [lo, hi) of the (ID-sorted) row `row` whose partner ID is >= key.
template <class IdView>
KOKKOS_INLINE_FUNCTION int lowerBoundInRow(const IdView& partner_id, int row, int lo, int hi,
                                           int key) {
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (partner_id(row, mid) < key)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

/// Builds the half list from complete, symmetric rows (after buildVerletRows): split, pair_start,
/// pair, pair_slot, pair_target, row_start and slot_pair, and loads pair_tangential from the slots.
/// Returns the number of slots whose partner does not list the particle (0 for rows built by
/// buildVerletRows; the host treats anything else as a broken invariant). Deterministic: the
/// pair order is fixed by the rows, and the offsets are integer scans.
template <class ExecSpace, class MemorySpace>
int buildPairList(const ExecSpace& space, const Kokkos::View<int*, MemorySpace>& id,
                  NeighborList<MemorySpace>& list) {
  const int n = list.size();
  auto count = list.count;
  auto partner = list.partner;
  auto partner_id = list.partner_id;
  auto split = list.split;
  auto pair_start = list.pair_start;
  auto row_start = list.row_start;
  Kokkos::parallel_for(
      "gavel::NeighborList::split", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i) {
        const int idi = id(i);
        int s = 0;
        while (s < count(i) && partner_id(i, s) < idi) ++s;
        split(i) = s;
      });
  int pairs = 0;
  Kokkos::parallel_scan(
      "gavel::NeighborList::pairStart", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i, int& partial, bool final) {
        if (final) pair_start(i) = partial;
        partial += count(i) - split(i);
        if (final && i == n - 1) pair_start(n) = partial;
      },
      pairs);
  int slots = 0;
  Kokkos::parallel_scan(
      "gavel::NeighborList::rowStart", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i, int& partial, bool final) {
        if (final) row_start(i) = partial;
        partial += count(i);
        if (final && i == n - 1) row_start(n) = partial;
      },
      slots);
  if (static_cast<int>(list.pair.extent(0)) < pairs) {
    const int room = pairs + pairs / 4 + 64;
    list.pair = Kokkos::View<int* [2], MemorySpace>("gavel::NeighborList::pair", room);
    list.pair_slot = Kokkos::View<int*, MemorySpace>("gavel::NeighborList::pair_slot", room);
    list.pair_target =
        Kokkos::View<int* [2], MemorySpace>("gavel::NeighborList::pair_target", room);
    list.pair_tangential =
        Kokkos::View<double*, MemorySpace>("gavel::NeighborList::pair_tangential", room);
  }
  if (static_cast<int>(list.slot_pair.extent(0)) < slots)
    list.slot_pair =
        Kokkos::View<int*, MemorySpace>("gavel::NeighborList::slot_pair", slots + slots / 4 + 64);
  list.pairs = pairs;
  auto pair = list.pair;
  auto pair_slot = list.pair_slot;
  auto pair_target = list.pair_target;
  auto pair_tangential = list.pair_tangential;
  auto slot_pair = list.slot_pair;
  auto tangential_force = list.tangential_force;
  int missing = 0;
  Kokkos::parallel_reduce(
      "gavel::NeighborList::pairs", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i, int& lost) {
        const int idi = id(i);
        const int first = split(i);
        for (int s = first; s < count(i); ++s) { // i is a: the pair is i's own
          const int p = pair_start(i) + (s - first);
          pair(p, 0) = i;
          pair(p, 1) = partner(i, s);
          pair_slot(p) = s;
          pair_target(p, 0) = row_start(i) + s;
          pair_tangential(p) = tangential_force(i, s);
          slot_pair(row_start(i) + s) = p;
        }
        for (int s = 0; s < first; ++s) { // i is b: find i in the row of a = partner
          const int j = partner(i, s);
          // i has the higher ID: in the tail of j's row
          const int lo = lowerBoundInRow(partner_id, j, split(j), count(j), idi);
          const bool found = lo < count(j) && partner_id(j, lo) == idi;
          const int p = pair_start(j) + (lo - split(j));
          slot_pair(row_start(i) + s) = found ? p : 0;
          if (found) pair_target(p, 1) = row_start(i) + s; // one b-slot per pair: no race
          lost += found ? 0 : 1;
        }
      },
      missing);
  return missing;
}

/// Writes pair_tangential into both slots of every pair (for the code that reads the rows:
/// observables, checkpoints, history transfer at a rebuild).
template <class ExecSpace, class MemorySpace>
void syncSlotHistory(const ExecSpace& space, const NeighborList<MemorySpace>& list) {
  auto count = list.count;
  auto row_start = list.row_start;
  auto slot_pair = list.slot_pair;
  auto pair_tangential = list.pair_tangential;
  auto tangential_force = list.tangential_force;
  Kokkos::parallel_for(
      "gavel::NeighborList::syncSlotHistory", Kokkos::RangePolicy<ExecSpace>(space, 0, list.size()),
      KOKKOS_LAMBDA(int i) {
        for (int s = 0; s < count(i); ++s)
          tangential_force(i, s) = pair_tangential(slot_pair(row_start(i) + s));
      });
}

/// Reads pair_tangential back from a's slot of every pair (after the rows' F_t were changed).
template <class ExecSpace, class MemorySpace>
void loadPairHistory(const ExecSpace& space, const NeighborList<MemorySpace>& list) {
  auto pair = list.pair;
  auto pair_slot = list.pair_slot;
  auto pair_tangential = list.pair_tangential;
  auto tangential_force = list.tangential_force;
  Kokkos::parallel_for(
      "gavel::NeighborList::loadPairHistory", Kokkos::RangePolicy<ExecSpace>(space, 0, list.pairs),
      KOKKOS_LAMBDA(int p) { pair_tangential(p) = tangential_force(pair(p, 0), pair_slot(p)); });
}

/// Copies the tangential history from the old rows into the new ones by partner ID; a pair not
/// found starts at zero. old_index(i) is the old local index of the particle now at i (the
/// identity unless the particles were reordered).
template <class ExecSpace, class MemorySpace>
void transferHistory(const ExecSpace& space, const NeighborList<MemorySpace>& old_list,
                     const Kokkos::View<int*, MemorySpace>& old_index,
                     NeighborList<MemorySpace>& list) {
  const int n = list.size();
  auto old_count = old_list.count;
  auto old_partner_id = old_list.partner_id;
  auto old_force = old_list.tangential_force;
  auto count = list.count;
  auto partner_id = list.partner_id;
  auto force = list.tangential_force;
  const bool have_old = old_count.extent(0) == static_cast<std::size_t>(n);
  Kokkos::parallel_for(
      "gavel::NeighborList::transferHistory", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i) {
        const int o = have_old ? old_index(i) : -1;
        const int old_m = have_old ? old_count(o) : 0;
        for (int s = 0; s < count(i); ++s) {
          const int key = partner_id(i, s);
          const int lo = lowerBoundInRow(old_partner_id, o, 0, old_m, key);
          force(i, s) = (lo < old_m && old_partner_id(o, lo) == key) ? old_force(o, lo) : 0.0;
        }
      });
}

/// Reorders the particles into cell order (cells sorted by ID inside), for memory locality.
/// Fills `old_index` (new -> old) and leaves the permuted state in `particles`; `scratch` is a
/// state of the same size whose buffers are exchanged with those of `particles`.
template <class ExecSpace, class MemorySpace>
void reorderParticles(const ExecSpace& space, const CellList<MemorySpace>& cells,
                      ParticleState<MemorySpace>& particles, ParticleState<MemorySpace>& scratch,
                      Kokkos::View<int*, MemorySpace>& old_index) {
  const int n = particles.size();
  Kokkos::deep_copy(space, old_index, cells.cell_particles);
  auto perm = old_index;
  auto src = particles;
  auto dst = scratch;
  Kokkos::parallel_for(
      "gavel::ParticleState::reorder", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
      KOKKOS_LAMBDA(int i) {
        const int o = perm(i);
        for (int k = 0; k < 2; ++k) {
          dst.position(i, k) = src.position(o, k);
          dst.velocity(i, k) = src.velocity(o, k);
          dst.force(i, k) = src.force(o, k);
          dst.reference_position(i, k) = src.reference_position(o, k);
        }
        dst.angular_velocity(i) = src.angular_velocity(o);
        dst.radius(i) = src.radius(o);
        dst.mass(i) = src.mass(o);
        dst.inertia(i) = src.inertia(o);
        dst.torque(i) = src.torque(o);
        dst.id(i) = src.id(o);
        dst.reference_radius(i) = src.reference_radius(o);
      });
  // The scratch state's arrays carry nothing between rebuilds (the row step writes its x, v, w
  // before it reads them); only the current ones were copied.
  std::swap(particles.position, scratch.position);
  std::swap(particles.velocity, scratch.velocity);
  std::swap(particles.angular_velocity, scratch.angular_velocity);
  std::swap(particles.radius, scratch.radius);
  std::swap(particles.mass, scratch.mass);
  std::swap(particles.inertia, scratch.inertia);
  std::swap(particles.force, scratch.force);
  std::swap(particles.torque, scratch.torque);
  std::swap(particles.id, scratch.id);
  std::swap(particles.reference_position, scratch.reference_position);
  std::swap(particles.reference_radius, scratch.reference_radius);
}

/// Local indices of partners after a rebuild are stored with the rows; the reference
/// positions and radii are reset so that the displacement criterion restarts.
template <class ExecSpace, class MemorySpace>
void resetReference(const ExecSpace& space, const ParticleState<MemorySpace>& particles) {
  auto position = particles.position;
  auto radius = particles.radius;
  auto reference_position = particles.reference_position;
  auto reference_radius = particles.reference_radius;
  Kokkos::parallel_for(
      "gavel::NeighborList::resetReference",
      Kokkos::RangePolicy<ExecSpace>(space, 0, particles.size()), KOKKOS_LAMBDA(int i) {
        reference_position(i, 0) = position(i, 0);
        reference_position(i, 1) = position(i, 1);
        reference_radius(i) = radius(i);
      });
}

/// The largest radius r_max [m] (the cell size of a rebuild is 2 r_max + s).
template <class ExecSpace, class MemorySpace>
double maxRadius(const ExecSpace& space, const ParticleState<MemorySpace>& particles) {
  double r_max = 0.0;
  auto radius = particles.radius;
  Kokkos::parallel_reduce(
      "gavel::System::maxRadius", Kokkos::RangePolicy<ExecSpace>(space, 0, particles.size()),
      KOKKOS_LAMBDA(int i, double& m) {
        if (radius(i) > m) m = radius(i);
      },
      Kokkos::Max<double>(r_max));
  return r_max;
}

/// index(i) = i for i in [0, n): the cell order of particles already in cell order, or the old
/// index of particles that were not moved.
template <class ExecSpace, class MemorySpace>
void fillIdentity(const ExecSpace& space, const Kokkos::View<int*, MemorySpace>& index, int n,
                  const char* label) {
  Kokkos::parallel_for(
      label, Kokkos::RangePolicy<ExecSpace>(space, 0, n), KOKKOS_LAMBDA(int i) { index(i) = i; });
}

} // namespace gavel::kernels
