#include "app/Ensemble.hpp"
#include "core/Error.hpp"
#include "core/FileLock.hpp"
#include "core/QuotedString.hpp"
#include "host/config/Config.hpp"
#include "host/run/Progress.hpp"
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <poll.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <toml.hpp>
#include <unistd.h>

namespace gavel::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "ensemble.toml";
constexpr const char* kLock = "ensemble.lock";
constexpr const char* kFormat = "gavel-ensemble";
constexpr std::int64_t kFormatVersion = 1;
/// The file descriptor on which a child reports its progress (`gavel run --progress-fd`).
constexpr int kChildProgressFd = 3;
/// A child is not started with less wall time than this left [s]: it could not get far.
constexpr double kMinimumChildSeconds = 5.0;

volatile std::sig_atomic_t g_ensemble_signal = 0;
extern "C" void onEnsembleSignal(int signal) {
  g_ensemble_signal = signal;
}

/// What DIR/ensemble.toml records: enough to start a missing sample the way the others were.
struct Manifest {
  std::string target; ///< preset name or absolute path of the TOML file
  std::string stem;   ///< the run files' prefix
  std::vector<std::int64_t> seeds;
  std::vector<std::string> sets; ///< --set of the new runs, in order (run.seed excluded)
  /// the ensemble's stop, eps_y [1]: --until-strain of the ensemble's start or of its latest
  /// resume that gave one; every sample (new or resumed) runs to it. 0: the configuration's
  /// end (loading.until_strain)
  double until_strain = 0.0;
  /// samples per process (--group); 1: a process each
  std::int64_t group = 1;
};

void writeManifest(const std::string& directory, const Manifest& m) {
  std::ostringstream text;
  text.precision(17);
  text << "# A gavel ensemble: one run file per seed, <stem>-seed<NNNN>.h5 beside this file.\n"
       << "# Written by gavel run --replicas/--seeds; continue it with: gavel run --resume "
       << directory << "\n"
       << "format = " << quotedString(kFormat) << "\n"
       << "format_version = " << kFormatVersion << "\n"
       << "target = " << quotedString(m.target) << "\n"
       << "stem = " << quotedString(m.stem) << "\n"
       << "seeds = [";
  for (std::size_t i = 0; i < m.seeds.size(); ++i) text << (i ? ", " : "") << m.seeds[i];
  text << "]\nsets = [";
  for (std::size_t i = 0; i < m.sets.size(); ++i)
    text << (i ? ", " : "") << quotedString(m.sets[i]);
  text << "]\n";
  if (m.until_strain > 0) text << "until_strain = " << m.until_strain << "\n";
  if (m.group > 1) text << "group = " << m.group << "\n";
  // written beside and renamed, so a kill leaves the old manifest or the new one, never half
  const std::string path = directory + "/" + kManifest;
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << text.str();
    out.flush();
    if (!out) throw Error("gavel run: cannot write " + temporary + ": " + std::strerror(errno));
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec)
    throw Error("gavel run: cannot rename " + temporary + " to " + path + ": " + ec.message());
}

Manifest readManifest(const std::string& directory) {
  const std::string path = directory + "/" + kManifest;
  Manifest m;
  try {
    const toml::value v = toml::parse(path);
    const auto format = toml::find<std::string>(v, "format");
    if (format != kFormat)
      throw Error("gavel run --resume: " + path + ": format = '" + format + "', expected '" +
                  kFormat + "'");
    const auto version = toml::find<std::int64_t>(v, "format_version");
    if (version != kFormatVersion)
      throw Error("gavel run --resume: " + path + ": format_version = " + std::to_string(version) +
                  ", this gavel reads " + std::to_string(kFormatVersion));
    m.target = toml::find<std::string>(v, "target");
    m.stem = toml::find<std::string>(v, "stem");
    m.seeds = toml::find<std::vector<std::int64_t>>(v, "seeds");
    m.sets = toml::find<std::vector<std::string>>(v, "sets");
    if (v.contains("until_strain")) m.until_strain = toml::find<double>(v, "until_strain");
    if (v.contains("group")) m.group = toml::find<std::int64_t>(v, "group");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("gavel run --resume: " + path + " is not a readable ensemble list: " + e.what());
  }
  if (m.seeds.empty() || m.stem.empty() || m.target.empty())
    throw Error("gavel run --resume: " + path + ": target, stem and seeds must not be empty");
  return m;
}

enum class SampleState { Waiting, Running, Done, OutOfTime, Interrupted, Failed, NotStarted };

struct Sample {
  std::int64_t seed = 0;
  std::string file; ///< its run file
  std::string log;  ///< its progress log (the child's stdout and stderr, appended)
  SampleState state = SampleState::Waiting;
  pid_t pid = -1;
  int progress_fd = -1; ///< read end of the child's progress pipe; -1: closed
  std::string pending;  ///< an incomplete line read from it
  // the child's last report
  std::string stage;
  std::int64_t stage_first_step = -1; ///< the stage's step counter at its first report
  std::int64_t stage_steps = 0;       ///< steps the child did in this stage so far
  std::int64_t steps_before = 0;      ///< steps of this process's earlier stages
  double strain_y = std::numeric_limits<double>::quiet_NaN();
  std::int64_t avalanches = -1;
  double fraction = 0.0; ///< of the loading done; 0 in preparation
  std::string outcome;   ///< how it ended, for the summary
  int end_status = -1;   ///< a grouped sample's exit status, from its "end STATUS" line; -1: none
};

/// The last non-empty line of a log, for a failure's message.
std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

/// One progress line of a child (writeProgressLine), or a grouped sample's "end STATUS".
void parseReport(Sample& s, const std::string& line) {
  std::istringstream in(line);
  if (line.rfind("end ", 0) == 0) { // a grouped sample's last line (app/Group.hpp)
    std::string word;
    int status = -1;
    if (in >> word >> status && status >= 0) s.end_status = status;
    return;
  }
  long long step = 0, avalanches = -1;
  std::string strain, fraction;
  if (!(in >> step >> strain >> avalanches >> fraction)) return;
  std::string stage;
  std::getline(in, stage);
  stage.erase(0, stage.find_first_not_of(' '));
  if (stage != s.stage) {
    s.steps_before += s.stage_steps;
    s.stage = stage;
    s.stage_first_step = step;
    s.stage_steps = 0;
  }
  s.stage_steps = step - s.stage_first_step;
  s.strain_y = std::strtod(strain.c_str(), nullptr);
  s.avalanches = avalanches;
  const double f = std::strtod(fraction.c_str(), nullptr);
  s.fraction = (stage == "loading" && f >= 0 && f <= 1) ? f : 0.0;
}

void drain(Sample& s) {
  char buffer[4096];
  for (;;) {
    const ssize_t got = read(s.progress_fd, buffer, sizeof buffer);
    if (got > 0) {
      s.pending.append(buffer, static_cast<std::size_t>(got));
      std::size_t end;
      while ((end = s.pending.find('\n')) != std::string::npos) {
        parseReport(s, s.pending.substr(0, end));
        s.pending.erase(0, end + 1);
      }
      continue;
    }
    if (got < 0 && errno == EINTR) continue;
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    close(s.progress_fd); // end of file (the child closed it) or an error
    s.progress_fd = -1;
    return;
  }
}

std::string formatSeconds(double seconds) {
  std::ostringstream s;
  s.precision(17);
  s << seconds;
  return s.str();
}

std::string formatStrain(double strain) {
  std::ostringstream s;
  s.precision(4);
  s << strain;
  return s.str();
}

/// Starts the child of one sample or of a group: `gavel run ...` or `gavel run-group ...`, its
/// output appended to the first sample's log, sample k's progress pipe on descriptor
/// kChildProgressFd + k.
void startChild(const std::vector<Sample*>& group, const std::vector<std::string>& args,
                bool set_threads, int threads_per_child) {
  std::vector<int> read_fds, write_fds; // the write ends above every descriptor dup2 targets
  const auto closeAll = [&]() {
    for (const int fd : read_fds) close(fd);
    for (const int fd : write_fds) close(fd);
  };
  for (std::size_t k = 0; k < group.size(); ++k) {
    int pipe_fds[2];
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
      const int e = errno;
      closeAll();
      throw Error(std::string("gavel run: cannot create a pipe: ") + std::strerror(e));
    }
    const int high = fcntl(pipe_fds[1], F_DUPFD_CLOEXEC, kChildProgressFd + kMaxGroupSize + 16);
    close(pipe_fds[1]);
    read_fds.push_back(pipe_fds[0]);
    if (high < 0) {
      const int e = errno;
      closeAll();
      throw Error(std::string("gavel run: cannot create a pipe: ") + std::strerror(e));
    }
    write_fds.push_back(high);
  }
  const std::string& log = group.front()->log;
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    const int e = errno;
    closeAll();
    throw Error("gavel run: cannot open the log " + log + ": " + std::strerror(e));
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string threads = std::to_string(threads_per_child);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    closeAll();
    close(log_fd);
    throw Error(std::string("gavel run: cannot start a process: ") + std::strerror(e));
  }
  if (pid == 0) {
    // the child: only async-signal-safe calls until exec
    prctl(PR_SET_PDEATHSIG, SIGTERM);    // checkpoint and stop when the ensemble's process dies
    if (getppid() != parent) _exit(143); // it died before the line above
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGHUP, SIG_DFL);
    dup2(log_fd, STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    // dup2 leaves the copy open across exec; the write ends lie above every target
    for (std::size_t k = 0; k < write_fds.size(); ++k)
      dup2(write_fds[k], kChildProgressFd + static_cast<int>(k));
    if (set_threads) setenv("OMP_NUM_THREADS", threads.c_str(), 1);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  for (const int fd : write_fds) close(fd);
  close(log_fd);
  for (std::size_t k = 0; k < group.size(); ++k) {
    Sample& s = *group[k];
    fcntl(read_fds[k], F_SETFL, O_NONBLOCK);
    s.pid = pid;
    s.progress_fd = read_fds[k];
    s.pending.clear();
    s.stage.clear();
    s.stage_steps = 0;
    s.end_status = -1;
    s.state = SampleState::Running;
  }
}

/// Reads a sample's exit status (its process's, or its "end STATUS" line in a group).
void finishCode(Sample& s, int code) {
  s.pid = -1;
  if (code == 0) {
    s.state = SampleState::Done;
    s.outcome = "done";
  } else if (code == host::kExitOutOfWallTime) {
    s.state = SampleState::OutOfTime;
    s.outcome = "stopped at the wall-time limit (checkpointed)";
  } else if (code == 128 + SIGINT || code == 128 + SIGTERM || code == 128 + SIGHUP) {
    s.state = SampleState::Interrupted;
    s.outcome = "stopped by signal " + std::to_string(code - 128);
  } else {
    s.state = SampleState::Failed;
    s.outcome = "failed (exit status " + std::to_string(code) + "): " + lastLine(s.log);
  }
}

/// Reads how a child ended into its sample.
void finishChild(Sample& s, int status) {
  s.pid = -1;
  if (WIFEXITED(status)) {
    finishCode(s, WEXITSTATUS(status));
  } else if (WIFSIGNALED(status)) {
    s.state = SampleState::Failed;
    s.outcome = "failed: killed by signal " + std::to_string(WTERMSIG(status));
  }
}

/// "1-4,7": the seeds as ranges, for messages.
std::string seedList(const std::vector<std::int64_t>& seeds) {
  std::string text;
  for (std::size_t i = 0; i < seeds.size();) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    if (!text.empty()) text += ",";
    text += std::to_string(seeds[i]);
    if (j > i) text += "-" + std::to_string(seeds[j]);
    i = j + 1;
  }
  return text;
}

/// The key of a --set assignment "key=value", without surrounding blanks.
std::string assignedKey(const std::string& assignment) {
  const std::string key = assignment.substr(0, assignment.find('='));
  const auto first = key.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return key.substr(first, key.find_last_not_of(" \t") + 1 - first);
}

bool ends(SampleState state) {
  return state != SampleState::Waiting && state != SampleState::Running;
}

} // namespace

void writeProgressLine(int fd, const host::ProgressReport& r) {
  dprintf(fd, "%lld %.17g %lld %.17g %s\n", static_cast<long long>(r.step), r.strain_y,
          static_cast<long long>(r.avalanches), r.fraction, r.stage.c_str());
}

void writeEndLine(int fd, int status) {
  dprintf(fd, "end %d\n", status);
}

std::vector<std::int64_t> parseSeeds(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return Error("gavel run: --seeds = '" + text + "' " + why +
                 "; expected seeds >= 0 and ascending ranges, e.g. 1-64 or 1,3,5-9");
  };
  std::vector<std::int64_t> seeds;
  std::size_t at = 0;
  const auto number = [&](std::size_t& p) -> std::int64_t {
    std::size_t end = p;
    while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    if (end == p || end - p > 15) throw bad("is not a list of seeds");
    const std::int64_t value = std::stoll(text.substr(p, end - p));
    p = end;
    return value;
  };
  if (text.empty()) throw bad("is empty");
  for (;;) {
    const std::int64_t first = number(at);
    std::int64_t last = first;
    if (at < text.size() && text[at] == '-') {
      ++at;
      last = number(at);
      if (last < first)
        throw bad("has the range " + std::to_string(first) + "-" + std::to_string(last) +
                  " descending");
    }
    if (last - first >= 1000000) throw bad("has more than 10^6 seeds in one range");
    for (std::int64_t s = first; s <= last; ++s) seeds.push_back(s);
    if (at == text.size()) break;
    if (text[at] != ',') throw bad("is not a list of seeds");
    ++at;
  }
  std::vector<std::int64_t> sorted = seeds;
  std::sort(sorted.begin(), sorted.end());
  const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
  if (twice != sorted.end()) throw bad("lists seed " + std::to_string(*twice) + " twice");
  return seeds;
}

bool isEnsembleDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(fs::path(path) / kManifest, ec);
}

std::string ensembleRunPath(const std::string& directory, const std::string& stem,
                            std::int64_t seed) {
  char number[32];
  std::snprintf(number, sizeof number, "%04lld", static_cast<long long>(seed));
  return directory + "/" + stem + "-seed" + number + ".h5";
}

int runEnsemble(const EnsembleOptions& options) {
  const host::RunOptions& run = options.run;
  if (!(run.max_wall_time > 0))
    throw Error("gavel run: --max-wall-time = " + formatSeconds(run.max_wall_time) +
                " is not a positive number of seconds");
  if (!(run.progress_interval > 0 && std::isfinite(run.progress_interval)))
    throw Error("gavel run: --progress-interval = " + formatSeconds(run.progress_interval) +
                " is not a positive number of seconds");
  if (run.until_strain_given && !(run.until_strain > 0 && run.until_strain < 1))
    throw Error("gavel run: --until-strain must be in (0, 1), got " +
                formatStrain(run.until_strain));
  if (options.jobs < 0)
    throw Error("gavel run: --jobs = " + std::to_string(options.jobs) +
                " is not a number of processes; expected >= 1 (or 0: one per core)");
  if (options.group < 0 || options.group > kMaxGroupSize)
    throw Error("gavel run: --group = " + std::to_string(options.group) +
                " is not a number of samples per process; expected 1 to " +
                std::to_string(kMaxGroupSize));

  Manifest manifest;
  std::string directory = options.directory;
  FileLock lock;
  if (options.resume) {
    if (!options.seeds.empty() || options.replicas > 0)
      throw Error("gavel run --resume " + directory +
                  ": --replicas and --seeds cannot be given on resume (the ensemble's seeds are "
                  "those of " +
                  directory + "/" + kManifest + ")");
    lock = FileLock::acquire(directory + "/" + kLock, FileLock::Mode::Exclusive,
                             "gavel run --resume " + directory, true);
    manifest = readManifest(directory);
    if (options.group > 0 && options.group != manifest.group) {
      manifest.group = options.group; // for this and later resumes
      writeManifest(directory, manifest);
    }
    // the ensemble's stop: a resume given --until-strain moves it, for this and later resumes
    if (run.until_strain_given) {
      manifest.until_strain = run.until_strain;
      writeManifest(directory, manifest);
    }
  } else {
    // the configuration is read and checked once here, so that bad input fails before any
    // process starts; the children read it again
    host::Config config = host::Config::load(run.target);
    bool seed_set = false;
    for (const auto& s : run.sets) {
      config.set(s);
      seed_set = seed_set || assignedKey(s) == "run.seed";
    }
    config.validate();
    if (options.group > 0) manifest.group = options.group;
    if (options.replicas < 0)
      throw Error("gavel run: --replicas = " + std::to_string(options.replicas) +
                  " is not a number of samples; expected >= 1");
    if (!options.seeds.empty()) {
      manifest.seeds = parseSeeds(options.seeds);
      if (seed_set)
        throw Error("gavel run: --seeds and --set run.seed both give seeds; give one of them");
      if (options.replicas > 0 &&
          static_cast<std::int64_t>(manifest.seeds.size()) != options.replicas)
        throw Error("gavel run: --replicas = " + std::to_string(options.replicas) +
                    " but --seeds = '" + options.seeds + "' lists " +
                    std::to_string(manifest.seeds.size()) +
                    " seeds; give one of them, or the same count");
    } else {
      // --replicas N alone: the seeds run.seed, run.seed + 1, ..., run.seed + N - 1
      for (std::int64_t k = 0; k < options.replicas; ++k)
        manifest.seeds.push_back(config.run.seed + k);
    }
    const std::string out = host::defaultOutput(config, run.target);
    manifest.stem = out.substr(0, out.size() - 3); // without ".h5"
    if (directory.empty()) directory = manifest.stem + "-ensemble";
    std::error_code ec;
    manifest.target =
        config.run.preset == run.target ? run.target : fs::absolute(run.target, ec).string();
    // every --set goes to the new runs in order; the seed's own --set run.seed=S comes last
    // and wins (with --replicas alone, a --set run.seed=S is the first seed)
    manifest.sets = run.sets;
    if (run.until_strain_given) manifest.until_strain = run.until_strain;
    fs::create_directories(directory, ec);
    if (ec)
      throw Error("gavel run: cannot create the ensemble folder " + directory + ": " +
                  ec.message());
    lock = FileLock::acquire(directory + "/" + kLock, FileLock::Mode::Exclusive,
                             "gavel run " + run.target + " --out " + directory, true);
    if (fs::exists(fs::path(directory) / kManifest) && !run.overwrite)
      throw Error("gavel run: " + directory + " holds an ensemble already (" + directory + "/" +
                  kManifest + "); continue it with gavel run --resume " + directory +
                  ", or give --overwrite to start it again");
    if (!run.overwrite)
      for (const auto seed : manifest.seeds) {
        const std::string file = ensembleRunPath(directory, manifest.stem, seed);
        if (fs::exists(file))
          throw Error("gavel run: " + file + " exists (seed " + std::to_string(seed) +
                      "); give --overwrite to replace the ensemble's files");
      }
    writeManifest(directory, manifest);
  }

  std::vector<Sample> samples(manifest.seeds.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].seed = manifest.seeds[i];
    samples[i].file = ensembleRunPath(directory, manifest.stem, manifest.seeds[i]);
    samples[i].log = samples[i].file.substr(0, samples[i].file.size() - 3) + ".log";
  }
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  // processes: one per sample, or one per group of manifest.group samples
  const std::int64_t processes =
      (static_cast<std::int64_t>(samples.size()) + manifest.group - 1) / manifest.group;
  const int jobs = std::min<std::int64_t>(options.jobs > 0 ? options.jobs : cores, processes);
  // the children share the cores: OpenMP runs get cores / jobs threads each (the bits do not
  // depend on the thread count), unless OMP_NUM_THREADS says otherwise
  const bool set_threads = std::getenv("OMP_NUM_THREADS") == nullptr;
  const int threads_per_child = std::max(1, cores / std::max(1, jobs));

  const auto deadline =
      std::isfinite(run.max_wall_time)
          ? run.start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(run.max_wall_time))
          : std::chrono::steady_clock::time_point::max();
  // one sample's `gavel run` arguments (without "gavel run"), its progress on descriptor `fd`
  const auto sampleArgs = [&](const Sample& s, double seconds_left, int fd) {
    std::vector<std::string> a;
    // a new ensemble starts every sample afresh; a resumed one continues the samples that have
    // a run file (a finished one returns at once) and starts those that have none
    const bool resume = options.resume && fs::exists(s.file);
    if (resume) {
      a.insert(a.end(), {"--resume", s.file});
    } else {
      a.insert(a.end(), {manifest.target, "--out", s.file});
      for (const auto& set : manifest.sets) a.insert(a.end(), {"--set", set});
    }
    if (options.resume)
      for (const auto& set : run.sets) a.insert(a.end(), {"--set", set});
    if (!resume) a.insert(a.end(), {"--set", "run.seed=" + std::to_string(s.seed)});
    if (manifest.until_strain > 0)
      a.insert(a.end(), {"--until-strain", formatSeconds(manifest.until_strain)});
    if (std::isfinite(seconds_left))
      a.insert(a.end(), {"--max-wall-time", formatSeconds(seconds_left)});
    // a group's samples take the resident step, which groups them; the bits do not change
    if (manifest.group > 1) a.insert(a.end(), {"--set", "run.step_kernel=resident"});
    a.insert(a.end(), {"--progress-interval", formatSeconds(run.progress_interval), "--progress-fd",
                       std::to_string(fd)});
    if (manifest.group > 1) a.insert(a.end(), {"--log", s.log});
    if (!options.resume && run.overwrite) a.push_back("--overwrite");
    return a;
  };
  // the child of a group: `gavel run ARGS` for one sample, `gavel run-group ARGS --next ARGS
  // ...` for several
  const auto childArgs = [&](const std::vector<Sample*>& group, double seconds_left) {
    std::vector<std::string> a{"gavel", manifest.group > 1 ? "run-group" : "run"};
    for (std::size_t k = 0; k < group.size(); ++k) {
      if (k > 0) a.push_back("--next");
      const auto one = sampleArgs(*group[k], seconds_left, kChildProgressFd + static_cast<int>(k));
      a.insert(a.end(), one.begin(), one.end());
    }
    return a;
  };

  host::Progress progress(run.quiet, run.progress_interval);
  {
    std::ostringstream line;
    line << "gavel: ensemble " << directory << ": " << samples.size() << " samples of "
         << manifest.target << " (seeds " << seedList(manifest.seeds) << "), ";
    if (manifest.group > 1)
      line << manifest.group << " to a process (one launch per batch), " << jobs
           << " processes at once";
    else
      line << jobs << " at once";
    line << "; each sample's log beside its run file";
    progress.note(line.str());
  }
  g_ensemble_signal = 0;
  std::signal(SIGINT, onEnsembleSignal);
  std::signal(SIGTERM, onEnsembleSignal);
  std::signal(SIGHUP, onEnsembleSignal);
  std::signal(SIGPIPE, SIG_IGN);
  // a fresh ensemble overwrites its samples' files (--overwrite): clear their old logs
  if (!options.resume && run.overwrite)
    for (const auto& s : samples) fs::remove(s.log);

  std::map<pid_t, std::vector<std::size_t>> running; // a process's samples
  std::size_t next = 0;
  const auto announce = [&](const Sample& s) {
    if (s.state == SampleState::Failed)
      progress.warn("gavel: seed " + std::to_string(s.seed) + " (" + s.file + ") " + s.outcome +
                    "; log: " + s.log + "; the other samples go on");
    else
      progress.note("gavel: seed " + std::to_string(s.seed) + ": " + s.outcome + " (" + s.file +
                    ")");
  };
  bool forwarded = false;
  for (;;) {
    const int signal_seen = g_ensemble_signal;
    if (signal_seen && !forwarded) {
      for (const auto& [pid, indices] : running) kill(pid, signal_seen);
      forwarded = true;
    }
    while (!signal_seen && running.size() < static_cast<std::size_t>(jobs) &&
           next < samples.size()) {
      const double left =
          deadline == std::chrono::steady_clock::time_point::max()
              ? std::numeric_limits<double>::infinity()
              : std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      std::vector<Sample*> group;
      std::vector<std::size_t> indices;
      while (next < samples.size() && static_cast<std::int64_t>(group.size()) < manifest.group) {
        indices.push_back(next);
        group.push_back(&samples[next++]);
      }
      if (left < kMinimumChildSeconds) {
        for (Sample* s : group) {
          s->state = SampleState::NotStarted;
          s->outcome = "not started: the wall time ran out";
        }
        continue;
      }
      startChild(group, childArgs(group, left), set_threads, threads_per_child);
      running[group.front()->pid] = indices;
    }
    if (running.empty()) break;
    // wait for progress or the end of a child
    std::vector<pollfd> fds;
    std::vector<std::size_t> owners;
    for (const auto& [pid, indices] : running)
      for (const std::size_t index : indices)
        if (samples[index].progress_fd >= 0) {
          fds.push_back({samples[index].progress_fd, POLLIN, 0});
          owners.push_back(index);
        }
    const int ready = poll(fds.data(), fds.size(), 200);
    if (ready > 0)
      for (std::size_t k = 0; k < fds.size(); ++k)
        if (fds[k].revents != 0) {
          Sample& s = samples[owners[k]];
          drain(s);
          // a grouped sample that has ended while its process runs on for the others
          if (s.end_status >= 0 && s.state == SampleState::Running) {
            finishCode(s, s.end_status);
            announce(s);
          }
        }
    int status = 0;
    pid_t done;
    while ((done = waitpid(-1, &status, WNOHANG)) > 0) {
      const auto it = running.find(done);
      if (it == running.end()) continue;
      for (const std::size_t index : it->second) {
        Sample& s = samples[index];
        if (s.progress_fd >= 0) drain(s);
        if (s.progress_fd >= 0) {
          close(s.progress_fd);
          s.progress_fd = -1;
        }
        if (s.state != SampleState::Running) continue; // announced at its "end" line
        // a grouped sample's own status when it said it; else its process's (one sample, or a
        // group that crashed)
        if (s.end_status >= 0)
          finishCode(s, s.end_status);
        else
          finishChild(s, status);
        announce(s);
      }
      running.erase(it);
    }
    // the ensemble's line: samples, strain range, events, aggregate rate and time left
    int count[7] = {0, 0, 0, 0, 0, 0, 0};
    long long steps = 0, events = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, fraction = 0.0;
    for (const auto& s : samples) {
      ++count[static_cast<int>(s.state)];
      steps += s.steps_before + s.stage_steps;
      if (s.avalanches > 0) events += s.avalanches;
      if (std::isfinite(s.strain_y)) {
        lo = std::min(lo, s.strain_y);
        hi = std::max(hi, s.strain_y);
      }
      fraction += ends(s.state) ? 1.0 : s.fraction;
    }
    std::ostringstream detail;
    detail << count[static_cast<int>(SampleState::Running)] << " running, "
           << count[static_cast<int>(SampleState::Done)] << " done, "
           << count[static_cast<int>(SampleState::Failed)] << " failed, "
           << count[static_cast<int>(SampleState::Waiting)] << " waiting of " << samples.size();
    if (hi >= lo) detail << " | eps_y " << formatStrain(lo) << " - " << formatStrain(hi);
    detail << " | avalanches " << events;
    progress.status("ensemble", detail.str(), steps, fraction / samples.size());
  }
  progress.clear();

  int failed = 0, stopped = 0, done_count = 0;
  for (const auto& s : samples) {
    failed += s.state == SampleState::Failed;
    done_count += s.state == SampleState::Done;
    stopped += s.state == SampleState::OutOfTime || s.state == SampleState::NotStarted ||
               s.state == SampleState::Interrupted || s.state == SampleState::Waiting;
  }
  std::ostringstream summary;
  summary << "gavel: ensemble " << directory << ": " << done_count << " done, " << failed
          << " failed, " << stopped << " stopped of " << samples.size();
  if (failed > 0) {
    summary << "; failed:";
    for (const auto& s : samples)
      if (s.state == SampleState::Failed) summary << " seed " << s.seed;
  }
  if (stopped > 0) summary << "; continue with: gavel run --resume " << directory;
  if (failed > 0)
    progress.warn(summary.str());
  else
    progress.note(summary.str());
  if (failed > 0) return 1;
  if (g_ensemble_signal) return 128 + g_ensemble_signal;
  return stopped > 0 ? host::kExitOutOfWallTime : 0;
}

} // namespace gavel::app
