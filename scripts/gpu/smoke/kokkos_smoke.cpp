// Smoke test for a Kokkos install (built by scripts/build-kokkos.sh, any backend): the
// constructs gavel's kernels rely on, each checked against a closed-form answer.
//   1. parallel_for over N elements                              x_i = i
//   2. parallel_reduce into a host scalar                        sum_i x_i = N(N-1)/2
//   3. parallel_reduce into a device View (no host wait)         same sum, read after deep_copy
//   4. TeamPolicy + TeamThreadRange parallel_reduce of a struct with operator+= (the shape of
//      a per-particle force/torque accumulation): per league row r, sum over j < M of
//      (1, j, r) gives (M, M(M-1)/2, r*M).
// Prints the execution space and "kokkos_smoke: N passed, 0 failed" on success; exits 1 on any
// mismatch. Written against the stable core API, so it also builds with Kokkos 4.x and 5.x.
#include <Kokkos_Core.hpp>

#include <cstdio>

namespace {

/// Sum of three doubles, reduced with operator+= (Kokkos::Sum needs reduction_identity below).
struct Triple {
  double count = 0.0;
  double index_sum = 0.0;
  double row_sum = 0.0;
  KOKKOS_INLINE_FUNCTION Triple& operator+=(const Triple& other) {
    count += other.count;
    index_sum += other.index_sum;
    row_sum += other.row_sum;
    return *this;
  }
};

} // namespace

namespace Kokkos {
template <>
struct reduction_identity<Triple> {
  KOKKOS_FORCEINLINE_FUNCTION static Triple sum() { return Triple{}; }
};
} // namespace Kokkos

namespace {

int check(const char* what, double got, double expected, int& failed) {
  const bool ok = got == expected;
  std::printf("  %-44s got %.1f expected %.1f %s\n", what, got, expected, ok ? "ok" : "MISMATCH");
  if (!ok) ++failed;
  return ok ? 1 : 0;
}

} // namespace

int main(int argc, char* argv[]) {
  int passed = 0;
  int failed = 0;
  {
    Kokkos::ScopeGuard guard(argc, argv);
    using ExecSpace = Kokkos::DefaultExecutionSpace;
    const ExecSpace space;
    std::printf("kokkos_smoke: Kokkos %d, execution space %s\n", KOKKOS_VERSION, ExecSpace::name());
    space.print_configuration(std::cout);

    constexpr int n = 6374;
    Kokkos::View<double*, ExecSpace::memory_space> x("gavel::smoke::x", n);
    Kokkos::parallel_for(
        "gavel::smoke::fill", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
        KOKKOS_LAMBDA(const int i) { x(i) = i; });

    double host_sum = 0.0;
    Kokkos::parallel_reduce(
        "gavel::smoke::reduce_host", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
        KOKKOS_LAMBDA(const int i, double& partial) { partial += x(i); }, host_sum);
    passed += check("parallel_reduce into host scalar", host_sum, 0.5 * n * (n - 1), failed);

    Kokkos::View<double, ExecSpace::memory_space> device_sum("gavel::smoke::device_sum");
    Kokkos::parallel_reduce(
        "gavel::smoke::reduce_device", Kokkos::RangePolicy<ExecSpace>(space, 0, n),
        KOKKOS_LAMBDA(const int i, double& partial) { partial += x(i); }, device_sum);
    double device_sum_host = 0.0;
    Kokkos::deep_copy(device_sum_host, device_sum);
    passed += check("parallel_reduce into device View", device_sum_host, 0.5 * n * (n - 1), failed);

    constexpr int rows = 37;
    constexpr int row_length = 129;
    Kokkos::View<Triple*, ExecSpace::memory_space> per_row("gavel::smoke::per_row", rows);
    using Team = Kokkos::TeamPolicy<ExecSpace>::member_type;
    Kokkos::parallel_for(
        "gavel::smoke::team_reduce", Kokkos::TeamPolicy<ExecSpace>(space, rows, Kokkos::AUTO),
        KOKKOS_LAMBDA(const Team& team) {
          int const r = team.league_rank();
          Triple row_total;
          Kokkos::parallel_reduce(
              Kokkos::TeamThreadRange(team, row_length),
              [=](int const j, Triple& partial) {
                Triple term;
                term.count = 1.0;
                term.index_sum = j;
                term.row_sum = r;
                partial += term;
              },
              row_total);
          Kokkos::single(Kokkos::PerTeam(team), [=]() { per_row(r) = row_total; });
        });
    auto per_row_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), per_row);
    int team_failed = 0;
    for (int r = 0; r < rows; ++r) {
      const Triple& t = per_row_host(r);
      if (t.count != row_length || t.index_sum != 0.5 * row_length * (row_length - 1) ||
          t.row_sum != double(r) * row_length) {
        ++team_failed;
      }
    }
    passed += check("TeamThreadRange reduce of struct: bad rows", team_failed, 0.0, failed);
    const Triple& last = per_row_host(rows - 1);
    passed += check("  last row count", last.count, row_length, failed);
    passed +=
        check("  last row index_sum", last.index_sum, 0.5 * row_length * (row_length - 1), failed);
    passed += check("  last row row_sum", last.row_sum, double(rows - 1) * row_length, failed);
  }
  std::printf("kokkos_smoke: %d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
