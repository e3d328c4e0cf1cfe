// The energy balance W = Delta U + Delta E_K + D_f + D_d (docs/method.md section 7) for a packing
// between moving walls, with and without friction and damping: bounded residual (no drift over 1e5
// steps), dt^2 scaling, and below 1e-4 of the cumulative work at the default timestep.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>

namespace {

using namespace gavel;

struct BalanceRun {
  std::vector<double> residual; ///< W - (dU + dE_K + D_f + D_d) per sample [J]
  std::vector<double> work;     ///< cumulative W per sample [J]
  double friction = 0, damping = 0, elastic = 0;
};

enum class Protocol {
  Isotropic, ///< all walls in by 0.05 % of the box over 60 % of the run, then half of it back out
  Biaxial,   ///< platens in (axial strain 2e-3 over the run), lateral walls servo at sigma
  Platens    ///< platens in as for Biaxial, lateral walls fixed (no servo: the same protocol
             ///< in physical time at every dt, which the per-step servo gain is not)
};

/// Runs `protocol` on a jammed packing prepared at `sigma` (Fixtures.hpp), with friction and
/// tangential history starting from zero. Samples every `stride` default steps; `refine`
/// divides the timestep (same physical protocol).
template <class Space>
BalanceRun runBalance(Protocol protocol, double sigma, double mu, double alpha,
                      std::int64_t duration_steps, int refine, int stride) {
  const auto& prep = test::preparedPacking(300, 4321, sigma);
  host::SystemParameters params;
  params.contact.friction = mu;
  params.damping.translational = params.damping.rotational = alpha;
  params.batch_steps = 1000;
  host::System<Space> system(Space(), params, prep.particles);
  system.setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  system.setTimestep(prep.dt / refine);
  const double width = prep.walls[1] - prep.walls[0], height = prep.walls[3] - prep.walls[2];
  const double duration = duration_steps * prep.dt;
  auto& c = system.control();
  if (protocol != Protocol::Isotropic) {
    if (protocol == Protocol::Biaxial) {
      c.wall_mode[kernels::kLeft] = c.wall_mode[kernels::kRight] =
          static_cast<int>(kernels::WallMode::Servo);
      c.wall_target_stress[kernels::kLeft] = c.wall_target_stress[kernels::kRight] = sigma;
      c.servo_reference_overlap = sigma / 1.0e9 * 2.0e-3;
    }
    c.wall_mode[kernels::kBottom] = c.wall_mode[kernels::kTop] =
        static_cast<int>(kernels::WallMode::Platen);
    c.platen_speed = 0.5 * 2.0e-3 * height / duration;
  } else {
    const double vx = 0.5 * 5e-4 * width / (0.6 * duration),
                 vy = 0.5 * 5e-4 * height / (0.6 * duration);
    c.wall_prescribed_velocity[kernels::kLeft] = vx;
    c.wall_prescribed_velocity[kernels::kRight] = -vx;
    c.wall_prescribed_velocity[kernels::kBottom] = vy;
    c.wall_prescribed_velocity[kernels::kTop] = -vy;
  }
  system.pushControl();
  BalanceRun run;
  double u0 = 0, ek0 = 0;
  bool first = true;
  auto sink = [&](const kernels::StepRecord* rows, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      const auto& r = rows[i];
      if (first) {
        u0 = r.energy.elastic_energy;
        ek0 = r.energy.kinetic_energy_onstep;
        first = false;
      }
      if (r.step % (static_cast<std::int64_t>(stride) * refine) != 0) continue;
      const double work = r.work[0] + r.work[1] + r.work[2] + r.work[3];
      run.work.push_back(work);
      run.residual.push_back(
          work - ((r.energy.elastic_energy - u0) + (r.energy.kinetic_energy_onstep - ek0) +
                  r.dissipated[kernels::kFriction] + r.dissipated[kernels::kDamping]));
      run.friction = r.dissipated[kernels::kFriction];
      run.damping = r.dissipated[kernels::kDamping];
      run.elastic = r.energy.elastic_energy - u0;
    }
  };
  const std::int64_t total = duration_steps * refine + 1;
  if (protocol != Protocol::Isotropic) {
    system.advance(total, sink);
  } else {
    const std::int64_t in = static_cast<std::int64_t>(0.6 * duration_steps) * refine;
    system.advance(in, sink);
    for (int k = 0; k < kernels::kWallCount; ++k) c.wall_prescribed_velocity[k] *= -0.75;
    system.pushControl();
    system.advance(total - in, sink);
  }
  return run;
}

void checkBounded(const BalanceRun& run, double mu, double alpha) {
  // relative residual r(t) = |R(t)| / max_{s <= t} |W(s)|, over the first and second halves
  double scale = 0.0, first_half = 0.0, second_half = 0.0;
  const std::size_t half = run.work.size() / 2;
  for (std::size_t k = 0; k < run.work.size(); ++k) {
    scale = std::max(scale, std::fabs(run.work[k]));
    if (scale == 0.0) continue;
    const double r = std::fabs(run.residual[k]) / scale;
    if (k < half)
      first_half = std::max(first_half, r);
    else
      second_half = std::max(second_half, r);
  }
  const double worst = std::max(first_half, second_half);
  WARN("mu " << mu << ", alpha " << alpha << ": max |W| " << scale << " J, D_f " << run.friction
             << " J, D_d " << run.damping << " J, dU " << run.elastic << " J, final residual "
             << run.residual.back() << " J; max |R|/|W| first half " << first_half
             << ", second half " << second_half);
  CHECK(scale > 0.0);
  if (mu > 0) CHECK(run.friction > 0.0);
  if (alpha > 0) CHECK(run.damping > 0.0);
  CHECK(worst < 1e-4); // default timestep: below 1e-4 of the cumulative work
  // no drift: the relative residual of the second half stays within a few times that of the
  // first (1e-8: the level below which the residual is a sum of rounding and O(dt^2) terms of
  // quasistatic motion)
  CHECK(second_half < 4.0 * first_half + 1e-8);
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Energy balance: bounded residual below 1e-4 of the work over 1e5 steps",
                        "[energy]", gavel::test::Backends) {
  struct Case {
    double mu, alpha;
  };
  // walls compress and release a packing jammed at 1e6 N/m: frictionless and frictional,
  // damped and undamped
  for (Case c : {Case{0.0, 0.0}, Case{0.5, 0.0}, Case{0.0, 0.05}, Case{0.5, 0.05}}) {
    const auto run =
        runBalance<TestType>(Protocol::Isotropic, 1.0e6, c.mu, c.alpha, 100000, 1, 1000);
    checkBounded(run, c.mu, c.alpha);
  }
  // the paper's loading: platens at constant speed, servo lateral walls at 1e5 N/m; friction
  // restarts from zero history, so the packing first slips, then is loaded
  for (Case c : {Case{0.5, 0.0}, Case{0.5, 0.05}}) {
    const auto run = runBalance<TestType>(Protocol::Biaxial, 1.0e5, c.mu, c.alpha, 100000, 1, 1000);
    checkBounded(run, c.mu, c.alpha);
  }
}

TEMPLATE_LIST_TEST_CASE("Energy balance: the residual scales as dt^2", "[energy]",
                        gavel::test::Backends) {
  // R at dt, dt/2 and dt/4 after the same 20000 default steps: the factor per halving is
  // sqrt(R(dt)/R(dt/4)), the geometric mean of the two halvings (slip events make a single
  // halving noisier). Undamped: platens with fixed lateral walls (the same protocol in
  // physical time at every dt). Damped: the biaxial protocol with servo; there the residual at
  // dt/4 of the platen protocol reaches the ~5e-9 J floor of rounding in the position updates.
  struct Case {
    double alpha;
    Protocol protocol;
    const char* name;
  };
  for (Case c :
       {Case{0.0, Protocol::Platens, "platens"}, Case{0.05, Protocol::Biaxial, "biaxial"}}) {
    double residual[3];
    for (int k = 0; k < 3; ++k)
      residual[k] = runBalance<TestType>(c.protocol, 1.0e5, 0.5, c.alpha, 20000, 1 << k, 1000)
                        .residual.back();
    const double per_halving = std::sqrt(residual[0] / residual[2]);
    WARN(c.name << ", mu 0.5, alpha " << c.alpha
                << ": residual after 20000 steps at dt, dt/2, dt/4: " << residual[0] << ", "
                << residual[1] << ", " << residual[2] << " J; factor per halving " << per_halving
                << " (single halvings " << residual[0] / residual[1] << ", "
                << residual[1] / residual[2] << ")");
    CHECK(per_halving == Approx(4.0).margin(0.5));
  }
}
