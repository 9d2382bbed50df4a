// snapplan-bench: the planning benchmark runner (docs/benchmarks.md). Runs a suite of
// problems, each several times in fresh processes, and prints a table of statuses, costs,
// times by phase, counts and memory with the thesis's numbers beside ours; writes JSON and
// CSV; compares with an earlier run; plans the same suite through a snapplan-server.
//
// Exit codes: 0 the suite ran (cases that failed are rows of the table); 2 a suite, a
// baseline or an option is unusable; 4 an output file could not be written; 6 --compare
// found a regression in counts (status, cost, QP iterations, nodes); a bad command line
// gets CLI11's message and code (≥ 100).
#include "snapplan/bench/measurement.h"
#include "snapplan/bench/report.h"
#include "snapplan/bench/scaling.h"
#include "snapplan/bench/suite.h"
#include "snapplan/planner/io/output_file.h"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace {

using namespace snapplan::bench;

constexpr int kExitInvalidInput = 2;
constexpr int kExitOutputFailed = 4;
constexpr int kExitRegression = 6;

struct Arguments {
  std::vector<std::string> suites{"thesis"};
  int runs = 0;  // 0: the suite's
  std::string json_path, csv_path, svg_path, baseline_path, filter;
  double threshold = 0.10;
  std::string branching = "most-violated";
  uint64_t seed = 1;
  int max_size = 1000000;
  double case_timeout = 120.0;
  int service_domain = -1;
  double service_timeout = 10.0;
  bool quiet = false;
};

// Progress on stderr: a bar redrawn in place on a terminal, else one line per case.
class Progress {
 public:
  Progress(size_t total, bool quiet) : total_(total), quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1) {}
  void running(size_t index, const std::string& name, int run, int runs) const {
    if (quiet_ || !terminal_) return;
    const size_t filled = total_ ? 30 * index / total_ : 30;
    std::cerr << "\r[" << std::string(filled, '#') << std::string(30 - filled, '.') << "] " << index + 1
              << "/" << total_ << " " << name << " run " << run + 1 << "/" << runs << "\033[K" << std::flush;
  }
  void done(size_t index, const CaseResult& result) const {
    if (quiet_) return;
    if (terminal_) std::cerr << "\r\033[K";
    if (!terminal_ || index + 1 == total_) {
      std::cerr << "[" << index + 1 << "/" << total_ << "] " << result.name << ": " << result.status;
      if (!result.runs.empty()) std::cerr << ", median " << result.total_s.median * 1e3 << " ms";
      std::cerr << "\n";
    }
  }

 private:
  size_t total_;
  bool quiet_, terminal_;
};

Suite chosen_suite(const Arguments& a) {
  Suite suite = a.suites.size() == 1 && a.suites.front() == "scaling" ? scaling_suite(a.seed, a.max_size)
                                                                      : load_suite(a.suites);
  if (!a.filter.empty())
    std::erase_if(suite.cases,
                  [&](const BenchCase& c) { return c.name.find(a.filter) == std::string::npos; });
  if (suite.cases.empty())
    throw std::invalid_argument("--filter " + a.filter + ": no case of the suite matches");
  if (a.runs > 0) suite.runs = a.runs;
  return suite;
}

SuiteReport run_suite(const Suite& suite, const Arguments& a) {
  MeasureOptions options;
  options.runs = suite.runs;
  options.case_timeout_s = a.case_timeout;
  options.plan.branching = a.branching == "first-violated" ? snapplan::solvers::BranchingRule::kFirstViolated
                                                           : snapplan::solvers::BranchingRule::kMostViolated;
  SuiteReport report{suite.name, suite.description, suite.runs, "branching " + a.branching, {}};
  const Progress progress(suite.cases.size(), a.quiet);
  for (size_t c = 0; c < suite.cases.size(); ++c) {
    const BenchCase& bench_case = suite.cases[c];
    report.cases.push_back(measure_offline(
        bench_case, options, [&](int run) { progress.running(c, bench_case.name, run, suite.runs); }));
    progress.done(c, report.cases.back());
  }
  if (a.service_domain >= 0) {
    // After every offline run: the client's DDS threads must not exist when the runner forks.
    const Progress service_progress(suite.cases.size(), a.quiet);
    measure_service(suite.cases, static_cast<uint32_t>(a.service_domain), suite.runs, a.service_timeout,
                    report.cases, [&](size_t c, int run) {
                      service_progress.running(c, suite.cases[c].name + " (service)", run, suite.runs);
                    });
    if (!a.quiet && isatty(STDERR_FILENO) == 1) std::cerr << "\r\033[K";
  }
  return report;
}

int write_outputs(const SuiteReport& report, const Arguments& a) {
  print_table(report, std::cout);
  const std::vector<GrowthFit> fits = fit_growth(report.cases);
  print_growth(fits, std::cout);
  if (!a.json_path.empty() && !snapplan::planner::write_output(a.json_path, json_text(report)))
    return kExitOutputFailed;
  if (!a.csv_path.empty() && !snapplan::planner::write_output(a.csv_path, csv_text(report)))
    return kExitOutputFailed;
  if (!a.svg_path.empty() && !snapplan::planner::write_output(a.svg_path, growth_svg(report.cases, fits)))
    return kExitOutputFailed;
  return 0;
}

int run_compare(const SuiteReport& report, const Arguments& a) {
  std::ifstream in(a.baseline_path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) {
    std::cerr << a.baseline_path << ": cannot read the baseline\n";
    return kExitInvalidInput;
  }
  Comparison comparison;
  try {
    comparison = compare(report, text.str(), {.count_threshold = a.threshold});
  } catch (const std::invalid_argument& e) {
    std::cerr << a.baseline_path << ": " << e.what() << "\n";
    return kExitInvalidInput;
  }
  std::cout << "\nagainst " << a.baseline_path << " (counts judged at +" << 100 * a.threshold
            << "%, cost at 1e-6; times only reported):\n";
  for (const std::string& line : comparison.lines) std::cout << "  " << line << "\n";
  std::cout << comparison.regressions << " regression(s)\n";
  return comparison.regressions > 0 ? kExitRegression : 0;
}

void add_options(CLI::App& app, Arguments& a) {
  app.add_option(
         "-s,--suite", a.suites,
         "a shipped suite (thesis, scaling), a suite file, a folder of problem files, or problem files")
      ->capture_default_str();
  app.add_option("-n,--runs", a.runs, "runs per case (default: the suite's)")->check(CLI::Range(1, 1000));
  app.add_option("--json", a.json_path, "write the results as JSON (snapplan.bench/1); - for stdout");
  app.add_option("--csv", a.csv_path, "write one CSV row per case; - for stdout");
  app.add_option("--svg", a.svg_path, "write the scaling families' growth as a log-log SVG plot");
  app.add_option("--compare", a.baseline_path, "an earlier --json run: print changes, exit 6 on a regression")
      ->check(CLI::ExistingFile);
  app.add_option("--threshold", a.threshold,
                 "relative increase of QP iterations or nodes that is a regression")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--branching", a.branching, "the collision search's branching rule")
      ->check(CLI::IsMember({"most-violated", "first-violated"}))
      ->capture_default_str();
  app.add_option("--seed", a.seed, "seed of the scaling suite's random families")->capture_default_str();
  app.add_option("--max-size", a.max_size, "scaling suite: leave out sizes above this")
      ->check(CLI::PositiveNumber);
  app.add_option("--filter", a.filter, "only the cases whose name contains this");
  app.add_option("--case-timeout", a.case_timeout, "s per run; a run still planning then is killed (hung)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--service", a.service_domain,
                 "also plan every case through a snapplan-server on this DDS domain (loopback-only unless "
                 "CYCLONEDDS_URI is set)")
      ->check(CLI::Range(0, 232));
  app.add_option("--service-timeout", a.service_timeout,
                 "s to wait for each reply; then the case is \"no reply\"")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "no progress on stderr");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "snapplan-bench: run a suite of planning problems and report times, counts and the thesis's numbers"};
  app.set_version_flag("--version", "snapplan-bench " SNAPPLAN_VERSION);
  Arguments a;
  add_options(app, a);
  CLI11_PARSE(app, argc, argv);
  Suite suite;
  try {
    suite = chosen_suite(a);
  } catch (const std::invalid_argument& e) {
    std::cerr << "snapplan-bench: " << e.what() << "\n";
    return kExitInvalidInput;
  }
  try {
    const SuiteReport report = run_suite(suite, a);
    if (const int code = write_outputs(report, a); code != 0) return code;
    return a.baseline_path.empty() ? 0 : run_compare(report, a);
  } catch (const std::exception& e) {
    std::cerr << "snapplan-bench: internal error (please report): " << e.what() << "\n";
    return 5;
  }
}
