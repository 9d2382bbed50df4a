#pragma once
// What the benchmark runner prints and writes (docs/benchmarks.md): a terminal table with
// the thesis's columns beside ours, JSON ("snapplan.bench/1") and CSV for machines, the
// growth of each scaling family with a self-contained SVG plot, and the comparison with an
// earlier run, which fails on counts (status, cost, QP iterations, nodes), never on times.
#include "snapplan/bench/measurement.h"

#include <ostream>
#include <string>
#include <vector>

namespace snapplan::bench {

struct SuiteReport {
  std::string suite, description;
  int runs = 0;
  std::string settings;  // the planner options that change counts ("branching most_violated")
  std::vector<CaseResult> cases;
};

void print_table(const SuiteReport& report, std::ostream& out);
std::string json_text(const SuiteReport& report);
std::string csv_text(const SuiteReport& report);

// The fitted growth of a scaling family: the median time to build and solve (the phases
// that grow with the problem; validation and the reports apart) ∝ size^exponent, by least
// squares on logarithms over the sizes solved to optimality (a run stopped by a limit
// measures the limit); fixed costs flatten it at small sizes, so the exponent between the
// two largest sizes is given too, with the time per unit (segment, box, vehicle) at the largest.
struct GrowthFit {
  std::string family;
  int points = 0;
  double exponent = 0.0;
  double last_exponent = 0.0;
  int largest = 0;
  double per_unit_s = 0.0;
};
std::vector<GrowthFit> fit_growth(const std::vector<CaseResult>& cases);
void print_growth(const std::vector<GrowthFit>& fits, std::ostream& out);
// Log-log plot of the median build + solve time against size, one line per family.
std::string growth_svg(const std::vector<CaseResult>& cases, const std::vector<GrowthFit>& fits);

struct CompareOptions {
  double count_threshold = 0.10;  // relative increase of QP iterations or nodes that is a regression
  double cost_tolerance = 1e-6;   // relative increase of the cost that is a regression
};
struct Comparison {
  std::vector<std::string> lines;  // one per case: what changed
  int regressions = 0;
};
// Against a run written by json_text. Throws std::invalid_argument when `baseline` is not one.
Comparison compare(const SuiteReport& current, const std::string& baseline, const CompareOptions& options);

}  // namespace snapplan::bench
