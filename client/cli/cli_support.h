#pragma once
// What the `snapplan` subcommands share: exit codes, reading inputs (a file or "-"), and
// printing validation errors.
//
// Exit codes (kExitCodes, printed by --help): 0 success; 2 invalid input (a file that is
// missing, malformed or fails validation); 3 no plan (infeasible constraints, a failed solve,
// or an unsafe or colliding plan, written for diagnosis); 4 a file could not be written; 5 an
// internal error; 6 not flyable (`plan --require-feasible`: a limit exceeded or undetermined,
// the plan written for diagnosis; `fly --max-error`: tracking error or saturation); a bad
// command line gets CLI11's message and its code (≥ 100).
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace snapplan::cli {

inline constexpr int kExitInvalidInput = 2;
inline constexpr int kExitSolveFailed = 3;
inline constexpr int kExitOutputFailed = 4;
inline constexpr int kExitInternalError = 5;
inline constexpr int kExitNotFlyable = 6;

inline constexpr const char* kExitCodes =
    "Exit codes: 0 success; 2 invalid input (a file missing, malformed or failing validation, or a bad "
    "value); 3 no plan (infeasible, a failed solve, unsafe or colliding: the file is written for "
    "diagnosis); 4 a file could not be written; 5 internal error; 6 not flyable (--require-feasible, fly "
    "--max-error); >= 100 a bad command line.";

// A subcommand and what runs when the command line chose it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// A number > 0, said plainly ("must be positive") rather than as a range up to DBL_MAX.
extern const CLI::Validator kPositive;

// `--fit-limits [MARGIN]` (plan and call): alone, fit to the limits (margin 1); with a value
// in (0, 1], to that fraction of each. `margin` stays 0 when the option is absent.
CLI::Option* add_fit_limits_option(CLI::App& command, double& margin);

// The whole of standard input ("-") or of a file; nullopt when it cannot be read.
std::optional<std::string> read_input(const std::string& path);
planner::ProblemReadResult read_problem_input(const std::string& path);
planner::PlanReadResult read_plan_input(const std::string& path);

void print_errors(const std::string& file, const std::vector<planner::ValidationError>& errors);

// A plan file with a trajectory (ok()), or nullopt after printing why not.
std::optional<planner::Plan> read_optimal_plan(const std::string& plan_path);

}  // namespace snapplan::cli
