// The per-step controller (kernels/Control.hpp, controlStep) on scripted step tallies, run on each
// backend in one device thread as the step's controller runs: the kinetic-energy gate changes
// state on the exact step where E_K crosses K_h = 3 K_D (>=) or K_r = 0.15 K_D (<); the servo
// moves each wall by the formula of its comment, with the sign that closes the force error, and
// halves the error per step on a linear wall spring; the boundary work is the trapezoid sum of
// force times displacement, which is exact for a linear spring.
#include "kernels/Control.hpp"
#include "tests/Backends.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace {

using gavel::kernels::ControlState;
using gavel::kernels::kBottom;
using gavel::kernels::kLeft;
using gavel::kernels::kRight;
using gavel::kernels::kTop;
using gavel::kernels::kWallCount;
using gavel::kernels::StepRecord;
using gavel::kernels::StepTally;

/// Runs controlStep once per tally, in order, in one thread of ExecSpace; returns the records
/// and leaves the final controller state in `c`.
template <class ExecSpace>
std::vector<StepRecord> runController(ControlState& c, const std::vector<StepTally>& tallies) {
  using Memory = typename ExecSpace::memory_space;
  const int n = static_cast<int>(tallies.size());
  Kokkos::View<ControlState, Memory> control("control");
  Kokkos::View<StepTally*, Memory> tally("tally", n);
  Kokkos::View<StepRecord*, Memory> records("records", n);
  auto control_host = Kokkos::create_mirror_view(control);
  auto tally_host = Kokkos::create_mirror_view(tally);
  control_host() = c;
  for (int k = 0; k < n; ++k) tally_host(k) = tallies[k];
  Kokkos::deep_copy(control, control_host);
  Kokkos::deep_copy(tally, tally_host);
  Kokkos::parallel_for(
      "gavel::test::controller", Kokkos::RangePolicy<ExecSpace>(0, 1), KOKKOS_LAMBDA(int) {
        for (int k = 0; k < n; ++k)
          gavel::kernels::controlStep(control(), tally(k), records(k), false);
      });
  Kokkos::fence();
  Kokkos::deep_copy(control_host, control);
  c = control_host();
  auto records_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), records);
  return std::vector<StepRecord>(records_host.data(), records_host.data() + n);
}

/// Four fixed walls (prescribed velocity 0) around [0, 1] x [0, 2] m, timestep 1e-6 s.
ControlState fixedBox() {
  ControlState c;
  c.kinematics.dt = 1.0e-6;
  c.kinematics.wall_position[kLeft] = 0.0;
  c.kinematics.wall_position[kRight] = 1.0;
  c.kinematics.wall_position[kBottom] = 0.0;
  c.kinematics.wall_position[kTop] = 2.0;
  c.rebuild_distance = 1.0; // no rebuild stop
  return c;
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Controller: the gate halts and resumes on the exact crossing step",
                        "[control]", gavel::test::Backends) {
  ControlState c = fixedBox();
  // K_D = N <m> (l_y eps_dot)^2 / 6 = 6 * 1 kg * (2 m * 0.5 /s)^2 / 6 = 1 J, exactly
  c.particle_count = 6.0;
  c.mean_mass = 1.0;
  c.strain_rate = 0.5;
  c.gate_enabled = 1;
  c.gate_network = 1; // the gate reads E_K of the disks with contacts
  c.driving = 1;
  const double kinetic_reference = 6.0 * 1.0 * (2.0 * 0.5) * (2.0 * 0.5) / 6.0;
  REQUIRE(kinetic_reference == 1.0);
  const double halt = 3.0 * kinetic_reference, resume = 0.15 * kinetic_reference;
  // E_K of the network per step [J]: it first reaches K_h at step 4, first falls below K_r at
  // step 11 (0.15 itself does not resume), reaches K_h again exactly at step 14 (>= halts)
  const std::vector<double> network = {0.5,  1.0,  2.9,  2.999,  3.001, 5.0,  2.0, 0.5,
                                       0.16, 0.15, 0.15, 0.1499, 0.1,   2.99, 3.0, 3.5};
  std::vector<StepTally> tallies(network.size());
  for (std::size_t k = 0; k < network.size(); ++k) {
    tallies[k].kinetic_energy_network = network[k] * kinetic_reference;
    tallies[k].kinetic_energy = 100.0; // all disks: far above K_h, but not what the gate reads
  }
  const auto records = runController<TestType>(c, tallies);
  // the steps where the state changes, computed from the thresholds here
  std::vector<int> expected_transition(network.size(), 0);
  bool driving = true;
  for (std::size_t k = 0; k < network.size(); ++k) {
    const double e = network[k] * kinetic_reference;
    if (driving && e >= halt) {
      driving = false;
      expected_transition[k] = -1;
    } else if (!driving && e < resume) {
      driving = true;
      expected_transition[k] = 1;
    }
  }
  const std::vector<int> literal = {0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0};
  REQUIRE(expected_transition == literal); // the script crosses where its comment says
  for (std::size_t k = 0; k < network.size(); ++k) {
    INFO("step " << k << ", E_K = " << network[k] << " K_D");
    CHECK(records[k].step == static_cast<std::int64_t>(k));
    CHECK(records[k].kinetic_reference == kinetic_reference);
    CHECK(records[k].energy.kinetic_energy_gate == network[k] * kinetic_reference);
    CHECK(records[k].transition == literal[k]);
    const int driving_after = (k < 4 || (k >= 11 && k < 14)) ? 1 : 0;
    CHECK(records[k].driving == driving_after);
  }
  CHECK(c.gate_transitions == 3);
  CHECK(c.stop_reason == 0); // stop_on_gate off: no stop

  SECTION("with stop_on_gate, the batch stops after the onset step") {
    ControlState s = fixedBox();
    s.particle_count = 6.0;
    s.mean_mass = 1.0;
    s.strain_rate = 0.5;
    s.gate_enabled = 1;
    s.stop_on_gate = 1;
    const auto first =
        runController<TestType>(s, std::vector<StepTally>(tallies.begin(), tallies.begin() + 5));
    CHECK(first[3].transition == 0);
    CHECK(first[4].transition == -1);
    CHECK(s.stop_reason == gavel::kernels::kStopGate);
    CHECK(s.kinematics.stop == 1);
  }
}

TEMPLATE_LIST_TEST_CASE("Controller: servo walls move by alpha (F - sigma L)/(k_w n_c) per step",
                        "[control]", gavel::test::Backends) {
  ControlState c;
  const double dt = 1.0e-6;          // [s]
  const double lx = 0.02, ly = 0.04; // [m]
  c.kinematics.dt = dt;
  c.kinematics.wall_position[kLeft] = -0.5 * lx;
  c.kinematics.wall_position[kRight] = 0.5 * lx;
  c.kinematics.wall_position[kBottom] = -0.5 * ly;
  c.kinematics.wall_position[kTop] = 0.5 * ly;
  c.rebuild_distance = 1.0;
  const double sigma = 1.0e5, k_w = 1.0e9, alpha = 0.5; // [N/m], [N/m], [1]
  const double reference = sigma / k_w * 2.0e-3;        // delta_ref [m]
  for (int w = 0; w < kWallCount; ++w) {
    c.wall_mode[w] = static_cast<int>(gavel::kernels::WallMode::Servo);
    c.wall_target_stress[w] = sigma;
  }
  c.wall_stiffness = k_w;
  c.servo_relaxation = alpha;
  c.servo_reference_overlap = reference;
  c.servo_cap = 1.0;     // |step| <= 2e-7 m
  c.servo_search = 0.01; // 2e-9 m inwards without contacts
  StepTally t;
  // left: 3 contacts, 4500 N against the target 1e5 N/m * 0.04 m = 4000 N: too much force
  for (int k = 0; k < 3; ++k) t.addWallForce(kLeft, 1500.0);
  t.wall_contacts[kLeft] = 3;
  // right: 2 contacts, 3600 N against 4000 N: too little
  for (int k = 0; k < 2; ++k) t.addWallForce(kRight, 1800.0);
  t.wall_contacts[kRight] = 2;
  // bottom: no contact; top: 1 contact, 10 kN against 1e5 * 0.02 = 2000 N: beyond the cap
  t.addWallForce(kTop, 1.0e4);
  t.wall_contacts[kTop] = 1;
  const ControlState before = c;
  runController<TestType>(c, {t});

  // outward displacement per the servo law: alpha (F - sigma L) / (k_w n_c), capped at
  // servo_cap delta_ref; without contacts servo_search delta_ref inwards
  const double out_left = alpha * (4500.0 - sigma * ly) / (k_w * 3);  // +8.33e-8 m
  const double out_right = alpha * (3600.0 - sigma * ly) / (k_w * 2); // -1e-7 m
  const double out_bottom = -0.01 * reference;                        // -2e-9 m
  const double out_top = 1.0 * reference;                             // capped at +2e-7 m
  REQUIRE(alpha * (1.0e4 - sigma * lx) / k_w > out_top);              // the cap binds
  // outwards is -x for the left wall, +x for the right, -y for the bottom, +y for the top
  const double expected_move[kWallCount] = {-out_left, out_right, -out_bottom, out_top};
  for (int w = 0; w < kWallCount; ++w) {
    INFO("wall " << w);
    CHECK(c.wall_velocity[w] == Approx(expected_move[w] / dt).epsilon(1e-12));
    const double moved = c.kinematics.wall_position[w] - before.kinematics.wall_position[w];
    // the position is rounded to its ulp (~3.5e-18 m here), the move is 1e-9 m or more
    CHECK(moved == Approx(expected_move[w]).epsilon(1e-7));
    CHECK(c.wall_move[w] == moved);
  }
  CHECK(c.wall_velocity[kLeft] < 0.0);   // too much force: the left wall backs off
  CHECK(c.wall_velocity[kRight] < 0.0);  // too little: the right wall closes in
  CHECK(c.wall_velocity[kBottom] > 0.0); // no contact: searches inwards
  CHECK(c.wall_velocity[kTop] > 0.0);    // too much: backs off, at the cap
  CHECK(c.servo_cap_hits == 1);
}

TEST_CASE("Controller: on a linear wall spring the servo halves the force error per step",
          "[control]") {
  // A left servo wall pressing on n_c contacts of stiffness k_w whose edge sits at x_e:
  // F = n_c k_w (p - x_e). One step moves the wall out by alpha (F - F_target)/(n_c k_w),
  // so the error F - F_target shrinks by (1 - alpha) per step.
  ControlState c = fixedBox();
  const double k_w = 1.0e9, alpha = 0.5, x_edge = -1.0e-6; // [N/m], [1], [m]
  const int contacts = 4;
  const double target_stress = 1000.0;             // [N/m]
  const double target_force = target_stress * 2.0; // l_y = 2 m [N]
  c.wall_mode[kLeft] = static_cast<int>(gavel::kernels::WallMode::Servo);
  c.wall_target_stress[kLeft] = target_stress;
  c.wall_stiffness = k_w;
  c.servo_relaxation = alpha;
  c.servo_reference_overlap = 1.0; // no cap
  std::vector<double> error;
  for (int step = 0; step < 12; ++step) {
    const double force = contacts * k_w * (c.kinematics.wall_position[kLeft] - x_edge);
    error.push_back(force - target_force);
    StepTally t;
    for (int k = 0; k < contacts; ++k) t.addWallForce(kLeft, force / contacts);
    t.wall_contacts[kLeft] = contacts;
    StepRecord r;
    gavel::kernels::controlStep(c, t, r, false);
  }
  REQUIRE(error[0] == Approx(4000.0 - target_force).epsilon(1e-9));
  for (std::size_t k = 1; k < error.size(); ++k) {
    INFO("step " << k);
    // the position (~1e-6 m) carries ~2e-22 m of rounding: ~1e-12 N on the ~1 N error of step 11
    CHECK(error[k] / error[k - 1] == Approx(1.0 - alpha).epsilon(1e-6));
  }
}

TEMPLATE_LIST_TEST_CASE("Controller: the wall work is the trapezoid sum of F dp, exact on a spring",
                        "[control]", gavel::test::Backends) {
  // The left wall moves inwards (+x) by d = 2^-20 m per step and the top wall inwards (-y) by
  // the same d, both into linear springs: F_n = F_0 + g n. The positions are multiples of 2^-20 m
  // (exact), the forces are exact in the fixed-point tally, so the sum is exact and equals the
  // integral of F over the displacement X = (N-1) d: W = F_0 X + g X^2 / (2 d).
  ControlState c;
  const double d = std::ldexp(1.0, -20);
  c.kinematics.dt = d; // [s]: the velocity is 1 m/s
  c.kinematics.wall_position[kLeft] = 0.0;
  c.kinematics.wall_position[kRight] = 1.0;
  c.kinematics.wall_position[kBottom] = 0.0;
  c.kinematics.wall_position[kTop] = 1.0;
  c.rebuild_distance = 1.0;
  c.wall_prescribed_velocity[kLeft] = 1.0;
  c.wall_prescribed_velocity[kTop] = -1.0;
  const int steps = 200;
  const double f0_left = 1000.0, g_left = 500.0; // [N], [N per step]
  const double f0_top = 20.0, g_top = 0.25;
  std::vector<StepTally> tallies(steps);
  for (int n = 0; n < steps; ++n) {
    tallies[n].addWallForce(kLeft, f0_left + g_left * n);
    tallies[n].addWallForce(kTop, f0_top + g_top * n);
    tallies[n].wall_contacts[kLeft] = tallies[n].wall_contacts[kTop] = 1;
  }
  const auto records = runController<TestType>(c, tallies);
  const double x = (steps - 1) * d;
  const double expected_left = f0_left * x + g_left * x * x / (2.0 * d);
  const double expected_top = f0_top * x + g_top * x * x / (2.0 * d);
  CHECK(records[0].work[kLeft] == 0.0); // no move measured yet
  CHECK(records[steps - 1].work[kLeft] == Approx(expected_left).epsilon(1e-14));
  CHECK(records[steps - 1].work[kTop] == Approx(expected_top).epsilon(1e-14));
  CHECK(records[steps - 1].work[kRight] == 0.0);
  CHECK(records[steps - 1].work[kBottom] == 0.0);
  CHECK(records[steps - 1].wall_position[kLeft] == x);
  CHECK(records[steps - 1].wall_position[kTop] == 1.0 - x);
  // after one move: (F_0 + F_1)/2 d
  CHECK(records[1].work[kLeft] == 0.5 * (f0_left + f0_left + g_left) * d);
}
