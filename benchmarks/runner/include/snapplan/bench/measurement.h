#pragma once
// Running the cases of a suite and measuring them (docs/benchmarks.md).
//
// Offline, every run of a case is planned in a fresh child process (fork): each run is a
// one-off plan with cold caches, as `snapplan plan` makes it; the child's peak resident
// memory is the run's; a run that crashes, runs out of memory or hangs past its limit is
// reported as such and the suite goes on. Through the service, the same problems go to a
// running snapplan-server with snapplan::Client, and the round trip is measured.
#include "snapplan/bench/run_record.h"
#include "snapplan/bench/suite.h"
#include "snapplan/planner/plan_options.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace snapplan::bench {

// Minimum, median and maximum of some values (all zero when there are none).
struct Spread {
  double min = 0.0, median = 0.0, max = 0.0;
  static Spread of(std::vector<double> values);
};

struct CaseResult {
  std::string name, figure, family, source;
  int size = 0;
  ThesisFigures thesis;
  // "missing" or "invalid" when the case could not be planned (error says why); otherwise
  // the first run's status ("mixed" if the runs disagree).
  std::string status;
  std::string error;
  std::vector<RunRecord> runs;
  Spread total_s;  // over the runs
  double median_validation_s = 0.0, median_build_s = 0.0, median_solve_s = 0.0, median_feasibility_s = 0.0,
         median_clearance_s = 0.0;
  long peak_rss_kb = 0;  // the largest over the runs

  // Through the service (--service): round trips, s, and the reply's status.
  bool service_run = false;
  std::string service_status;  // a plan status name, a reply status, or "no reply"
  std::string service_error;
  Spread round_trip_s;

  const RunRecord* first() const { return runs.empty() ? nullptr : &runs.front(); }
  bool planned() const;  // the runs gave plans (optimal, feasible, timeout)
};

struct MeasureOptions {
  int runs = 5;
  double case_timeout_s = 120.0;  // per run: a child still planning then is killed ("hung")
  planner::PlanOptions plan;      // the branching rule, the backend, …; feasibility per case
};

// The record of one plan (in this process): what a child sends back.
RunRecord record_of(const planner::Plan& plan, const planner::Problem& problem);

// Every run of one case offline. `progress(run)` is called before each run.
CaseResult measure_offline(const BenchCase& bench_case, const MeasureOptions& options,
                           const std::function<void(int)>& progress);

// The suite's cases through a snapplan-server on `domain` (loopback-only unless
// CYCLONEDDS_URI is set), `runs` calls each, into `results` (matched by index). A case
// whose call gets no final reply within `timeout_s` is "no reply" after that one call.
void measure_service(const std::vector<BenchCase>& cases, uint32_t domain, int runs, double timeout_s,
                     std::vector<CaseResult>& results, const std::function<void(size_t, int)>& progress);

}  // namespace snapplan::bench
