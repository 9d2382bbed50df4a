#pragma once
// What the benchmark runner (snapplan-bench) runs: suites of cases, each a problem with the
// numbers the thesis reports for it. A suite is a shipped name (benchmarks/suites/<name>/),
// a suite file (format "snapplan.suite/1", docs/benchmarks.md), a folder of problem files,
// or problem files; the scaling suites are generated (scaling.h).
#include "snapplan/planner/model/problem.h"

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace snapplan::bench {

// What the thesis reports for a case (Table 7.1; §6.3.2's peaks), shown beside ours.
struct ThesisFigures {
  std::optional<double> n_q, n_p, n_k, n_b;
  std::optional<double> t1_s, t_opt_s;  // time to the first solution, to the proven optimum
  std::optional<double> peak_speed;     // m/s
  std::optional<double> peak_tilt_deg;  // degrees
  bool any() const;
  // Every figure by its name in suite files and the runner's JSON.
  std::array<std::pair<const char*, std::optional<double>*>, 8> named();
};

struct BenchCase {
  std::string name;              // unique in its suite
  std::string figure;            // the thesis figure or section it reproduces; may be empty
  std::string description;       // the problem file's
  std::string family;            // scaling suites: the family ("chain", "corridor", "boxes", "team")
  int size = 0;                  // and its size (segments, boxes or vehicles)
  std::filesystem::path source;  // the problem file, when read from one
  std::optional<planner::Problem> problem;  // nullopt: `error` says why
  std::string error;                        // missing file, invalid problem
  ThesisFigures thesis;
  bool feasibility = true;  // attach the feasibility report (PlanOptions::feasibility)
};

struct Suite {
  std::string name;
  std::string description;
  int runs = 5;  // per case, unless the command line says otherwise
  std::vector<BenchCase> cases;
};

// Where the shipped suites are: $SNAPPLAN_SUITES, else the source tree's benchmarks/suites.
std::filesystem::path shipped_suites_folder();

// The suite a command line names. A shipped suite's name, a suite file, a folder (its
// suite.json, else every *.json problem file in it, each a case) or problem files (several
// specs: one suite of them all). Throws std::invalid_argument when a spec names nothing or a
// suite file is malformed (with the JSON path); a case whose problem is missing or invalid
// stays in the suite with its error, so the run reports it and goes on.
Suite load_suite(const std::vector<std::string>& specs);

// A problem file as a case named after its stem.
BenchCase case_from_file(const std::filesystem::path& path);

}  // namespace snapplan::bench
