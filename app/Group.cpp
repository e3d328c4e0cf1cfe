#include "app/Group.hpp"
#include "app/Ensemble.hpp"
#include "core/Error.hpp"
#include "host/SampleGroup.hpp"
#include "host/run/Preparation.hpp"
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <unistd.h>

namespace gavel::app {

namespace {

extern "C" void requestGroupStop(int signal) {
  host::g_stop_requested = signal;
}

/// One member's run on its own thread, holding the group's host lock except while it waits
/// for a group launch; returns its exit status.
int runMember(host::SampleGroup& group, GroupMember& m) {
  std::unique_lock<std::mutex> held(group.hostLock());
  host::SampleGroup::enter(held);
  std::FILE* log = nullptr;
  if (!m.log.empty()) {
    log = std::fopen(m.log.c_str(), "a");
    if (log) std::setvbuf(log, nullptr, _IOLBF, 0);
  }
  std::FILE* out = log != nullptr ? log : stderr;
  if (!m.log.empty() && log == nullptr)
    std::fprintf(stderr, "gavel run-group: cannot open the log %s: %s; messages go here\n",
                 m.log.c_str(), std::strerror(errno));
  m.run.log = out;
  m.run.grouped = true;
  if (m.progress_fd >= 0) {
    const int fd = m.progress_fd;
    m.run.on_progress_interval = 1.0;
    m.run.on_progress = [fd](const host::ProgressReport& r) { writeProgressLine(fd, r); };
  }
  int status = 1;
  try {
    status = host::runCommand(m.run);
  } catch (const std::exception& e) {
    std::fprintf(out, "%s\n", e.what());
    status = 1;
  }
  group.leave();
  if (m.progress_fd >= 0) writeEndLine(m.progress_fd, status);
  if (log != nullptr) std::fclose(log);
  return status;
}

} // namespace

int runGroup(std::vector<GroupMember>& members) {
  if (members.empty()) throw Error("gavel run-group: no samples given");
  host::g_stop_requested = 0;
  std::signal(SIGINT, requestGroupStop);
  std::signal(SIGTERM, requestGroupStop);
  std::signal(SIGHUP, requestGroupStop);
  std::signal(SIGPIPE, SIG_IGN); // a reader gone: the progress writes fail, the runs go on
  host::SampleGroup group(static_cast<int>(members.size()));
  std::vector<int> status(members.size(), 1);
  std::vector<std::thread> threads;
  threads.reserve(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    try {
      threads.emplace_back([&, i]() { status[i] = runMember(group, members[i]); });
    } catch (const std::exception& e) {
      // the members without a thread leave at once, so that the others do not wait for them
      std::lock_guard<std::mutex> held(group.hostLock());
      for (std::size_t j = i; j < members.size(); ++j) {
        group.leave();
        std::fprintf(stderr, "gavel run-group: cannot start a thread for %s: %s\n",
                     members[j].run.out.empty() ? members[j].run.resume.c_str()
                                                : members[j].run.out.c_str(),
                     e.what());
        if (members[j].progress_fd >= 0) writeEndLine(members[j].progress_fd, 1);
      }
      break;
    }
  }
  for (auto& t : threads) t.join();
  // how much the launches were shared: batches per launch, from 1 (none) to the group's size;
  // how many batches a preparing sample's shorter one cut (host/SampleGroup.hpp); and how much
  // of the wall time the launches took (the rest: host work, which runs one sample at a time)
  std::fprintf(stderr,
               "gavel run-group: %zu samples, %lld group launches for %lld batches (%.3g per "
               "launch), %lld cut at a pacing batch; %.4g s of %.4g s in the launches, %.3g ms "
               "each, %.4g s from the first launch to the end of the last\n",
               members.size(), static_cast<long long>(group.launches()),
               static_cast<long long>(group.batches()),
               group.launches() > 0 ? static_cast<double>(group.batches()) / group.launches() : 0.0,
               static_cast<long long>(group.cut()), group.launchSeconds(), group.seconds(),
               group.launches() > 0 ? 1e3 * group.launchSeconds() / group.launches() : 0.0,
               group.launchSpanSeconds());
  // the host work between batches that System::advance and the driver time, summed over the
  // samples (it runs one sample at a time; the rest of the span outside the launches is the
  // driver's other work, the lock's hand-overs and the samples' start and end)
  std::string phases;
  for (int p = 0; p < host::SampleGroup::kPhases; ++p) {
    char part[64];
    std::snprintf(part, sizeof part, "%s%s %.4g", p ? ", " : "", host::SampleGroup::phaseName(p),
                  group.hostSeconds(p));
    phases += part;
  }
  std::fprintf(stderr, "gavel run-group: host work between batches [s]: %s\n", phases.c_str());
  for (const int s : status)
    if (s != 0) return s;
  return 0;
}

} // namespace gavel::app
