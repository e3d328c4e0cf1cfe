#pragma once
/// \file Report.hpp
/// The report of `gavel analyze` over one or more runs, and its writers: Markdown (a Table II-like
/// table, the interevent and Bi-test summary, the correlations, the problems), JSON (the schema of
/// docs/analysis.md, read by scripts) and CSV (one row of scalars per run).
#include "analysis/AnalysisOptions.hpp"
#include "analysis/PooledExponents.hpp"
#include "analysis/RunAnalysis.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace gavel::analysis {

/// Version of the JSON schema (docs/analysis.md); raised when a key changes meaning or goes.
inline constexpr int report_schema_version = 1;

enum class ReportFormat { Markdown, Json, Csv };

/// "md", "json" or "csv"; throws gavel::Error otherwise.
ReportFormat parseReportFormat(const std::string& name);

struct AnalysisReport {
  AnalysisOptions options;
  std::vector<RunReport> runs;
  PooledCorrelations pooled;
  PooledExponents pooled_exponents; ///< the exponents of runs of one configuration pooled

  /// True when some statistic of some run could not be computed.
  bool incomplete() const;
};

void writeReport(std::ostream& out, const AnalysisReport& report, ReportFormat format);
void writeMarkdown(std::ostream& out, const AnalysisReport& report);
void writeJson(std::ostream& out, const AnalysisReport& report);
void writeCsv(std::ostream& out, const AnalysisReport& report);

/// The JSON object of one run (as in the "runs" array), e.g. for the /analysis group.
std::string runJson(const RunReport& run, const AnalysisOptions& options);
/// The JSON object of the options.
std::string optionsJson(const AnalysisOptions& options);

/// The paper's notation: value with the error in its last digits, e.g. 1.71(8), 1.77(16),
/// 4(16); two significant digits of error when its first digit is 1, one otherwise.
std::string formatWithError(double value, double error);

} // namespace gavel::analysis
