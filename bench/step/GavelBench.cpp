// gavel-bench: throughput of the DEM step on dense confined polydisperse packings (the layout of
// the host or CUDA build's default, or the row step with --layout rows).
//
// For each N: tiles a cached jammed packing (Packing.hpp) to N disks, checks it (contacts per
// disk, overlaps, a quiet warm-up), then times
//   - full steps through System::advance (the production loop: step kernel, controller,
//     neighbour rebuilds at their natural rate), best of --repeats runs of --steps steps;
//   - neighbour rebuilds (System::rebuildNeighbors: cell list, reordering, Verlet rows,
//     history transfer), per rebuild;
//   - a forces-only pass of the same kernels (StepKernels::setForcesOnly: contacts and walls);
//   - the controller alone (block reduction + controlStep), and an empty launch of the step's
//     TeamPolicy (the per-launch overhead of the backend).
// integration = full step - amortised rebuilds - forces - controller. Prints a table and one
// JSON line per case; optionally the STREAM bandwidth and LAMMPS data files of the packings.
#include "bench/step/Packing.hpp"
#include "bench/step/Stream.hpp"
#include "host/System.hpp"
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace gavel;
using clock_type = std::chrono::steady_clock;

double seconds(clock_type::time_point a, clock_type::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// CPU time of the process, all threads [s]: with one thread, the step's cost without the
/// time other processes took from this core (spin-waiting threads count with several).
double cpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

struct Options {
  std::vector<int> sizes{5000, 20000, 100000, 1000000};
  int tile = 5000;
  std::uint64_t seed = 1;
  double sigma = 1.0e5;
  double friction = 0.5;
  double particle_steps = 4.0e7; ///< steps per timed run = max(min_steps, this / N)
  int min_steps = 20;
  long max_steps = 0; ///< most steps per timed run (0: no limit)
  long steps = 0;     ///< fixed steps per timed run (0: from particle_steps)
  int repeats = 3;
  int warmup = 200;
  int rebuild_repeats = 5;
  int segments = 0; ///< SystemParameters::wavefront_segments (0: automatic, -1: two passes)
  std::string layout = "pairs"; ///< SystemParameters::layout: "pairs" or "rows"
  std::string cache;
  std::string lammps_dir;
  std::string json_path;
  bool stream = false;
  bool no_time = false;
  std::size_t stream_elements = std::size_t(1) << 25;
};

struct CaseResult {
  int n = 0;
  long steps = 0;
  double best_full = 0, best_forces = 0, best_control = 0, best_launch = 0;
  double cpu_full = 0, cpu_forces = 0; ///< CPU seconds of the best runs
  double rebuild_best = 0, rebuild_mean = 0;
  long rebuilds_in_run = 0;
  host::Observables obs;
  double max_overlap = 0, max_seam_overlap = 0, mean_radius = 0;
  long seam_contacts = 0;
  double warm_kinetic = 0, warm_elastic = 0, warm_max_displacement = 0;
  double stress_x = 0, stress_y = 0;
  double end_kinetic = 0, end_elastic = 0, end_max_displacement = 0; ///< after the timed runs
  double full_all[16] = {};
  int capacity = 0;
  double mean_listed = 0;
  int segments = 0, deferred_blocks = 0, ring_blocks = 0, blocks = 0, lookahead = 0; ///< plan
};

struct EmptyTeamFunctor {
  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member&) const {}
};

template <class Space>
CaseResult runCase(const Options& opt, const bench::Packing& tile, int n) {
  using System = host::System<Space>;
  using memory_space = typename Space::memory_space;
  using Launch = kernels::StepLaunch<Space>;
  CaseResult r;
  r.n = n;
  if (n % tile.tile_size != 0)
    throw Error("gavel-bench: N = " + std::to_string(n) + " is not a multiple of the tile size " +
                std::to_string(tile.tile_size));
  const auto packing = bench::tilePacking(tile, n / tile.tile_size);
  if (!opt.lammps_dir.empty()) {
    const std::string path = opt.lammps_dir + "/packing-" + std::to_string(n) + ".data";
    bench::writeLammpsData(packing, path, packing.dt);
    std::printf("# wrote %s (+ .vars)\n", path.c_str());
  }
  r.steps = opt.steps > 0
                ? opt.steps
                : std::max<long>(opt.min_steps, static_cast<long>(opt.particle_steps / n));
  if (opt.steps <= 0 && opt.max_steps > 0) r.steps = std::min(r.steps, opt.max_steps);
  host::SystemParameters params;
  params.contact.friction = opt.friction;
  params.batch_steps = static_cast<int>(std::min<long>(r.steps, 1000));
  params.wavefront_segments = opt.segments;
  params.layout = opt.layout == "rows" ? host::StepLayout::Rows : host::StepLayout::Pairs;
  const Space space;
  System system(space, params, packing.particles);
  system.setWalls(packing.walls[0], packing.walls[1], packing.walls[2], packing.walls[3]);
  system.setTimestep(packing.dt);

  // the packing: contacts per disk, overlaps (all, across tile seams)
  r.obs = system.observe();
  {
    const auto h = system.hostParticles();
    auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), system.neighbors().count);
    auto partner =
        Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), system.neighbors().partner);
    long listed = 0;
    double radius_sum = 0;
    for (int i = 0; i < n; ++i) {
      radius_sum += h.radius[i];
      listed += count(i);
      for (int s = 0; s < count(i); ++s) {
        const int j = partner(i, s);
        const double dx = h.x[j] - h.x[i], dy = h.y[j] - h.y[i];
        const double overlap = h.radius[i] + h.radius[j] - std::sqrt(dx * dx + dy * dy);
        if (overlap <= 0) continue;
        r.max_overlap = std::max(r.max_overlap, overlap);
        if (h.id[i] / tile.tile_size != h.id[j] / tile.tile_size) {
          r.max_seam_overlap = std::max(r.max_seam_overlap, overlap);
          if (h.id[i] < h.id[j]) ++r.seam_contacts;
        }
      }
    }
    r.mean_radius = radius_sum / n;
    r.mean_listed = static_cast<double>(listed) / n;
    r.capacity = system.neighborCapacity();
    const auto& plan = system.wavefront();
    r.segments = plan.segments;
    r.deferred_blocks = plan.deferred_blocks;
    r.ring_blocks = plan.ring_blocks;
    r.blocks = plan.blocks;
    r.lookahead = plan.lookahead;
  }

  // a quiet warm-up: the kinetic energy must stay far below the elastic energy
  const long rebuilds_before_warmup = system.rebuilds();
  system.advance(opt.warmup);
  {
    const auto& c = system.control();
    r.warm_kinetic = c.energy.kinetic_energy;
    r.warm_elastic = c.energy.elastic_energy;
    r.warm_max_displacement = c.max_displacement;
    const double lx =
        c.kinematics.wall_position[kernels::kRight] - c.kinematics.wall_position[kernels::kLeft];
    const double ly =
        c.kinematics.wall_position[kernels::kTop] - c.kinematics.wall_position[kernels::kBottom];
    r.stress_x = 0.5 * (c.wall_force[kernels::kLeft] + c.wall_force[kernels::kRight]) / ly;
    r.stress_y = 0.5 * (c.wall_force[kernels::kBottom] + c.wall_force[kernels::kTop]) / lx;
  }
  const long warmup_rebuilds = system.rebuilds() - rebuilds_before_warmup;
  (void)warmup_rebuilds;
  if (opt.no_time) return r;

  // full steps
  r.best_full = 1e300;
  for (int k = 0; k < opt.repeats; ++k) {
    const long before = system.rebuilds();
    space.fence();
    const double c0 = cpuSeconds();
    const auto t0 = clock_type::now();
    system.advance(r.steps);
    space.fence();
    const double t = seconds(t0, clock_type::now());
    if (k < 16) r.full_all[k] = t;
    if (t < r.best_full) {
      r.best_full = t;
      r.cpu_full = cpuSeconds() - c0;
      r.rebuilds_in_run = system.rebuilds() - before;
    }
  }

  r.end_kinetic = system.control().energy.kinetic_energy;
  r.end_elastic = system.control().energy.elastic_energy;
  r.end_max_displacement = system.control().max_displacement;

  // neighbour rebuilds
  r.rebuild_best = 1e300;
  double rebuild_total = 0;
  for (int k = 0; k < opt.rebuild_repeats; ++k) {
    const auto t0 = clock_type::now();
    system.rebuildNeighbors();
    space.fence();
    const double t = seconds(t0, clock_type::now());
    r.rebuild_best = std::min(r.rebuild_best, t);
    rebuild_total += t;
  }
  r.rebuild_mean = rebuild_total / opt.rebuild_repeats;

  // forces only: the step kernel on a private controller copy, so the system is not advanced
  const int blocks = (n + Launch::block_size - 1) / Launch::block_size;
  Kokkos::View<kernels::ControlState, memory_space> control("gavel::bench::control");
  Kokkos::View<kernels::StepTally*, memory_space> block_tally("gavel::bench::block_tally", blocks);
  Kokkos::View<int*, memory_space> errors("gavel::bench::errors", kernels::kErrorKinds);
  Kokkos::View<kernels::StepRecord*, memory_space> records("gavel::bench::records", r.steps);
  Kokkos::deep_copy(errors, INT_MAX);
  auto control_host = Kokkos::create_mirror_view(control);
  control_host() = system.control();
  control_host().kinematics.stop = 0;
  control_host().stop_reason = 0;
  control_host().rebuild_distance = 1e300; // the controller copy never asks for a rebuild
  control_host().batch_base = control_host().step;
  Kokkos::deep_copy(control, control_host);
  auto f = system.makeStepKernels();
  f.setControl(control, block_tally, errors);
  f.setForcesOnly(true);
  const Kokkos::TeamPolicy<Space> policy(space, blocks, Launch::team_size);
  r.best_forces = 1e300;
  for (int k = 0; k < opt.repeats; ++k) {
    space.fence();
    const double c0 = cpuSeconds();
    const auto t0 = clock_type::now();
    for (long s = 0; s < r.steps; ++s) f.launch(space);
    space.fence();
    const double t = seconds(t0, clock_type::now());
    if (t < r.best_forces) {
      r.best_forces = t;
      r.cpu_forces = cpuSeconds() - c0;
    }
  }

  // the controller alone, as System::advance runs it after every step
  kernels::ControlFunctor<Space, memory_space> controller{control, block_tally, records, errors,
                                                          blocks};
  constexpr bool host_controller =
      Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible;
  const auto control_policy = kernels::stepPolicy<decltype(controller)>(space, 1);
  r.best_control = 1e300;
  for (int k = 0; k < opt.repeats; ++k) {
    control_host().step = control_host().batch_base;
    Kokkos::deep_copy(control, control_host);
    space.fence();
    const auto t0 = clock_type::now();
    for (long s = 0; s < r.steps; ++s) {
      if constexpr (host_controller) {
        space.fence();
        controller.runOnHost();
      } else {
        Kokkos::parallel_for("gavel::bench::controller", control_policy, controller);
      }
    }
    space.fence();
    r.best_control = std::min(r.best_control, seconds(t0, clock_type::now()));
  }

  // an empty launch of the step's policy
  r.best_launch = 1e300;
  for (int k = 0; k < opt.repeats; ++k) {
    space.fence();
    const auto t0 = clock_type::now();
    for (long s = 0; s < r.steps; ++s)
      Kokkos::parallel_for("gavel::bench::emptyLaunch", policy, EmptyTeamFunctor{});
    space.fence();
    r.best_launch = std::min(r.best_launch, seconds(t0, clock_type::now()));
  }
  return r;
}

void printHeader() {
  std::printf("%9s %6s %5s %4s %9s %7s | %8s %9s %8s %8s %8s %8s %7s | %5s %6s %9s %9s %9s\n", "N",
              "steps", "thr", "rb", "Mps/s", "cpu_ns", "step_us", "nb_ms/rb", "nb_us/st",
              "force_us", "integ_us", "ctrl_us", "lnch_us", "Z", "listed", "ovl_max/r", "seam/r",
              "KE/U");
}

void printCase(const CaseResult& r, int threads) {
  const double per = 1e6 / r.steps;
  const double step = r.best_full * per;
  const double nb_step = r.rebuilds_in_run * r.rebuild_best * per;
  const double forces = r.best_forces * per, control = r.best_control * per;
  const double integration = step - nb_step - forces - control;
  std::printf("%9d %6ld %5d %4ld %9.3f %7.1f | %8.1f %9.3f %8.2f %8.1f %8.1f %8.2f %7.2f | %5.2f "
              "%6.2f %9.2e %9.2e %9.2e\n",
              r.n, r.steps, threads, r.rebuilds_in_run, r.n * r.steps / r.best_full * 1e-6,
              r.cpu_full / (static_cast<double>(r.n) * r.steps) * 1e9, step, r.rebuild_best * 1e3,
              nb_step, forces, integration, control, r.best_launch * per, r.obs.coordination,
              r.mean_listed, r.max_overlap / r.mean_radius, r.max_seam_overlap / r.mean_radius,
              r.warm_kinetic / r.warm_elastic);
}

std::string caseJson(const CaseResult& r, int threads, const Options& opt) {
  const double per = 1.0 / r.steps;
  const double step = r.best_full * per;
  const double nb_step = r.rebuilds_in_run * r.rebuild_best * per;
  const double forces = r.best_forces * per, control = r.best_control * per;
  std::ostringstream o;
  o.precision(6);
  o << "{\"bench\":\"gavel-step\",\"n\":" << r.n << ",\"threads\":" << threads
    << ",\"omp_proc_bind\":\"" << env("OMP_PROC_BIND") << "\",\"omp_places\":\""
    << env("OMP_PLACES") << "\",\"layout\":\"" << opt.layout << "\",\"steps\":" << r.steps
    << ",\"repeats\":" << opt.repeats << ",\"seconds\":" << r.best_full << ",\"seconds_all\":[";
  for (int k = 0; k < std::min(opt.repeats, 16); ++k) o << (k ? "," : "") << r.full_all[k];
  o << "],\"particle_steps_per_second\":" << r.n * r.steps / r.best_full
    << ",\"rebuilds\":" << r.rebuilds_in_run << ",\"split_seconds_per_step\":{\"step\":" << step
    << ",\"neighbor_amortized\":" << nb_step << ",\"forces\":" << forces
    << ",\"integration\":" << step - nb_step - forces - control << ",\"controller\":" << control
    << ",\"empty_launch\":" << r.best_launch * per << "},\"cpu_seconds\":{\"full\":" << r.cpu_full
    << ",\"forces\":" << r.cpu_forces
    << "},\"neighbor_rebuild_seconds\":{\"best\":" << r.rebuild_best
    << ",\"mean\":" << r.rebuild_mean << "}"
    << ",\"packing\":{\"tile\":" << opt.tile << ",\"seed\":" << opt.seed
    << ",\"sigma\":" << opt.sigma << ",\"friction\":" << opt.friction
    << ",\"contacts_per_disk\":" << r.obs.coordination
    << ",\"mechanical_coordination\":" << r.obs.coordination_mechanical
    << ",\"listed_per_disk\":" << r.mean_listed << ",\"capacity\":" << r.capacity
    << ",\"mean_overlap_over_r\":" << r.obs.mean_overlap / r.mean_radius
    << ",\"max_overlap_over_r\":" << r.max_overlap / r.mean_radius
    << ",\"max_seam_overlap_over_r\":" << r.max_seam_overlap / r.mean_radius
    << ",\"seam_contacts\":" << r.seam_contacts << ",\"porosity\":" << r.obs.porosity
    << ",\"stress_x\":" << r.stress_x << ",\"stress_y\":" << r.stress_y
    << ",\"warmup_steps\":" << opt.warmup
    << ",\"warmup_kinetic_over_elastic\":" << r.warm_kinetic / r.warm_elastic
    << ",\"warmup_max_displacement\":" << r.warm_max_displacement
    << "},\"fused_step\":{\"segments\":" << r.segments << ",\"blocks\":" << r.blocks
    << ",\"deferred_blocks\":" << r.deferred_blocks << ",\"ring_blocks\":" << r.ring_blocks
    << ",\"lookahead\":" << r.lookahead << "},\"kinetic_energy_end\":" << r.end_kinetic
    << ",\"elastic_energy_end\":" << r.end_elastic
    << ",\"max_displacement_end\":" << r.end_max_displacement << ",\"load\":\"" << loadAverage()
    << "\"}";
  return o.str();
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"gavel-bench: particle-steps per second of the DEM step on dense confined packings"};
  Options opt;
  app.add_option("--sizes", opt.sizes, "particle counts (multiples of --tile)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--tile", opt.tile, "disks per jammed tile")->capture_default_str();
  app.add_option("--seed", opt.seed, "seed of the tile")->capture_default_str();
  app.add_option("--sigma", opt.sigma, "wall stress of the tile [N/m]")->capture_default_str();
  app.add_option("--friction", opt.friction, "mu during the timed steps")->capture_default_str();
  app.add_option("--particle-steps", opt.particle_steps, "N * steps per timed run")
      ->capture_default_str();
  app.add_option("--min-steps", opt.min_steps, "fewest steps per timed run")->capture_default_str();
  app.add_option("--max-steps", opt.max_steps, "most steps per timed run (0: no limit)")
      ->capture_default_str();
  app.add_option("--steps", opt.steps, "steps per timed run (overrides --particle-steps)");
  app.add_option("--repeats", opt.repeats, "timed runs per case (the best counts)")
      ->capture_default_str();
  app.add_option("--warmup", opt.warmup, "untimed steps before timing (the quiet check)")
      ->capture_default_str();
  app.add_option("--rebuild-repeats", opt.rebuild_repeats, "timed neighbour rebuilds")
      ->capture_default_str();
  app.add_option("--cache", opt.cache,
                 "tile cache directory (default $GAVEL_CACHE/bench or ~/.cache/gavel/bench)");
  app.add_option("--lammps", opt.lammps_dir,
                 "write packing-<N>.data (+ .vars) for LAMMPS into this directory");
  app.add_option("--segments", opt.segments,
                 "segments of the fused step on host backends (0: one per thread, -1: two passes)")
      ->capture_default_str();
  app.add_option("--layout", opt.layout,
                 "contacts per pair (\"pairs\": two passes, or fused on host backends) or per "
                 "row (\"rows\": one pass, kernels/RowPass.hpp)")
      ->check(CLI::IsMember({"pairs", "rows"}))
      ->capture_default_str();
  app.add_option("--json", opt.json_path, "append the JSON lines to this file");
  app.add_flag("--stream", opt.stream, "measure copy and triad bandwidth first");
  app.add_option("--stream-elements", opt.stream_elements, "doubles per stream array")
      ->capture_default_str();
  app.add_flag("--no-time", opt.no_time,
               "build and check the packings (and write LAMMPS files) only");
  CLI11_PARSE(app, argc, argv);
  if (opt.cache.empty()) opt.cache = bench::defaultCacheDirectory();
  if (opt.repeats < 1 || opt.rebuild_repeats < 1) {
    std::fprintf(stderr, "gavel-bench: --repeats and --rebuild-repeats must be >= 1\n");
    return 2;
  }

  Kokkos::ScopeGuard guard(argc, argv);
  using Space = Kokkos::DefaultExecutionSpace;
  const int threads = Space().concurrency();
  std::FILE* json = opt.json_path.empty() ? nullptr : std::fopen(opt.json_path.c_str(), "a");
  auto emit = [&](const std::string& line) {
    std::printf("%s\n", line.c_str());
    if (json) {
      std::fprintf(json, "%s\n", line.c_str());
      std::fflush(json);
    }
  };
  std::printf(
      "# gavel-bench: %s, Kokkos %d (%s), %d threads, OMP_PROC_BIND=%s OMP_PLACES=%s, load %s\n",
      cpuModel().c_str(), KOKKOS_VERSION, Space::name(), threads, env("OMP_PROC_BIND").c_str(),
      env("OMP_PLACES").c_str(), loadAverage().c_str());
  {
    // what a launch of each kernel passes (kernels/StepLaunch.hpp stepPolicy: Kokkos 3.4 sends a
    // functor of 512 bytes or more through constant memory unless it is told otherwise)
    using M = Space::memory_space;
    std::printf("# functor bytes: pair pass %zu, particle pass %zu, row step %zu, controller %zu, "
                "resident step %zu\n",
                sizeof(kernels::PairFunctor<Space, M>), sizeof(kernels::StepFunctor<Space, M>),
                sizeof(kernels::RowStep<Space, M>), sizeof(kernels::ControlFunctor<Space, M>),
                sizeof(kernels::ResidentStep<Space, M>));
  }
  try {
    if (opt.stream) {
      const auto s = bench::measureStream(Space(), opt.stream_elements, 10);
      std::printf(
          "# stream: %zu doubles per array, copy %.2f GB/s, triad %.2f GB/s (STREAM counting); "
          "with write-allocate %.2f / %.2f GB/s\n",
          s.elements, s.copyBandwidth() * 1e-9, s.triadBandwidth() * 1e-9,
          s.copyBandwidthRfo() * 1e-9, s.triadBandwidthRfo() * 1e-9);
      std::ostringstream o;
      o << "{\"bench\":\"gavel-stream\",\"threads\":" << threads << ",\"elements\":" << s.elements
        << ",\"copy_bytes_per_second\":" << s.copyBandwidth()
        << ",\"triad_bytes_per_second\":" << s.triadBandwidth()
        << ",\"copy_bytes_per_second_rfo\":" << s.copyBandwidthRfo()
        << ",\"triad_bytes_per_second_rfo\":" << s.triadBandwidthRfo() << ",\"load\":\""
        << loadAverage() << "\"}";
      emit(o.str());
    }
    bench::PreparationOptions prep;
    prep.sigma = opt.sigma;
    prep.friction = opt.friction;
    const auto tile = bench::loadOrPrepareTile(opt.tile, opt.seed, prep, opt.cache, true);
    std::vector<std::string> lines;
    printHeader();
    for (int n : opt.sizes) {
      const auto r = runCase<Space>(opt, tile, n);
      printCase(r, threads);
      std::fflush(stdout);
      lines.push_back(caseJson(r, threads, opt));
    }
    for (const auto& l : lines) emit(l);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    if (json) std::fclose(json);
    return 1;
  }
  if (json) std::fclose(json);
  return 0;
}
