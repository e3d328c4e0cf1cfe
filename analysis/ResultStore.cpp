#include "analysis/ResultStore.hpp"
#include "core/FileLock.hpp"

#include "analysis/Report.hpp"
#include "core/Error.hpp"
#include "core/Hdf5.hpp"

#include <cmath>
#include <filesystem>

namespace gavel::analysis {

StoreTarget parseStoreTarget(const std::string& name) {
  if (name == "file" || name == "run") return StoreTarget::RunFile; // "run": the old name
  if (name == "sidecar") return StoreTarget::Sidecar;
  if (name == "none") return StoreTarget::None;
  throw Error("gavel analyze: --store must be none, sidecar or file, got '" + name + "'");
}

std::string storePath(const std::string& run_file, StoreTarget target) {
  switch (target) {
  case StoreTarget::RunFile:
    return run_file;
  case StoreTarget::Sidecar: {
    std::filesystem::path path(run_file);
    return (path.parent_path() / (path.stem().string() + ".analysis.h5")).string();
  }
  case StoreTarget::None:
    return "";
  }
  return "";
}

void storeResults(const RunReport& run, const AnalysisOptions& options, StoreTarget target) {
  if (target == StoreTarget::None) return;
  const std::string path = storePath(run.file, target);
  try {
    // exclusive: a run writing the file, or anyone reading it, refuses the store
    std::error_code error;
    const FileLock lock =
        std::filesystem::is_regular_file(path, error)
            ? FileLock::acquire(path, FileLock::Mode::Exclusive, "gavel analyze --store")
            : FileLock();
    hdf5::File file =
        target == StoreTarget::RunFile  ? hdf5::File::open(path, hdf5::Access::ReadWrite)
        : std::filesystem::exists(path) ? hdf5::File::open(path, hdf5::Access::ReadWrite)
                                        : hdf5::File::create(path);
    if (target == StoreTarget::Sidecar) {
      file.writeAttribute("format", "gavel-analysis");
      file.writeAttribute("run_file", run.file);
    }
    if (file.exists("analysis")) file.remove("analysis");
    hdf5::Group group = file.createGroup("analysis");
    group.writeAttribute("schema_version", static_cast<std::int64_t>(report_schema_version));
    group.writeAttribute("events", static_cast<std::int64_t>(run.events));
    const auto scalar = [&group](const std::string& name, double value) {
      group.writeAttribute(name, value); // NaN where not computed
    };
    const auto& gamma = run.mainGamma(options);
    scalar("kappa", run.kappa ? run.kappa->truncated.exponent : NAN);
    scalar("kappa_error", run.kappa ? run.kappa->truncated.error : NAN);
    scalar("epsilon", run.epsilon ? run.epsilon->truncated.exponent : NAN);
    scalar("epsilon_error", run.epsilon ? run.epsilon->truncated.error : NAN);
    scalar("gamma", gamma ? gamma->exponent : NAN);
    scalar("gamma_error", gamma ? gamma->error : NAN);
    const BiTest* bi = run.firstBiTest();
    scalar("ks_statistic", bi ? bi->ks.statistic : NAN);
    scalar("p_value", bi ? bi->p_value : NAN);
    group.writeAttribute("errors", static_cast<std::int64_t>(run.errors.size()));
    group.writeStringDataset("report_json", runJson(run, options),
                             "gavel analyze results of this run (docs/analysis.md schema)");
    group.writeStringDataset("options_json", optionsJson(options), "gavel analyze options");
    file.flush();
  } catch (const Error& error) {
    throw Error("gavel analyze: cannot store the results in " + path + " (" + error.what() +
                "); use --store sidecar or --store none");
  }
}

} // namespace gavel::analysis
