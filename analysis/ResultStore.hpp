#pragma once
/// \file ResultStore.hpp
/// Stores the results of `gavel analyze` in HDF5, next to the data they come from: a group
/// `/analysis` in the run file itself (the default, replacing an earlier one), or the same group
/// in a file of its own `<run>.analysis.h5`. The group holds the run's JSON object (dataset
/// `report_json`) and the options (dataset `options_json`), and the headline numbers as
/// attributes (kappa, kappa_error, epsilon, epsilon_error, gamma, gamma_error, ks_statistic,
/// p_value, events, schema_version), so that h5py users need not parse JSON.
#include "analysis/AnalysisOptions.hpp"
#include "analysis/RunAnalysis.hpp"

#include <string>

namespace gavel::analysis {

enum class StoreTarget { RunFile, Sidecar, None };

/// "run", "sidecar" or "none"; throws gavel::Error otherwise.
StoreTarget parseStoreTarget(const std::string& name);

/// The file a store goes to for a run file (the run file itself, or `<stem>.analysis.h5` next to
/// it); "" for StoreTarget::None.
std::string storePath(const std::string& run_file, StoreTarget target);

/// Writes the /analysis group; throws gavel::Error naming the file when it cannot.
void storeResults(const RunReport& run, const AnalysisOptions& options, StoreTarget target);

} // namespace gavel::analysis
