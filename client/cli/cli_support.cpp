#include "cli_support.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

namespace snapplan::cli {

using namespace snapplan::planner;

const CLI::Validator kPositive(
    [](std::string& text) {
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !(value > 0.0) || !std::isfinite(value))
        return "must be a positive number, got " + text;
      return std::string();
    },
    "POSITIVE");

CLI::Option* add_fit_limits_option(CLI::App& command, double& margin) {
  return command
      .add_option(
          "--fit-limits", margin,
          "slow each vehicle's plan by its minimal feasible time scale when that is above 1 (exact time "
          "scaling; a feasible plan is not sped up); MARGIN in (0, 1] fits to that fraction of every "
          "limit (0.9: 10 % in hand), the reports staying against the real limits")
      ->expected(0, 1)
      ->default_str("1")
      ->check(CLI::Range(1e-3, 1.0));
}

std::optional<std::string> read_input(const std::string& path) {
  std::ostringstream text;
  if (path == "-") {
    text << std::cin.rdbuf();
    return text.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  text << in.rdbuf();
  return in.good() || in.eof() ? std::optional<std::string>(text.str()) : std::nullopt;
}

ProblemReadResult read_problem_input(const std::string& path) {
  const auto text = read_input(path);
  if (!text) return {std::nullopt, {{"", "cannot read problem file " + path}}};
  return read_problem_text(*text);
}

PlanReadResult read_plan_input(const std::string& path) {
  const auto text = read_input(path);
  if (!text) return {std::nullopt, {{"", "cannot read plan file " + path}}};
  return read_plan_text(*text);
}

void print_errors(const std::string& file, const std::vector<ValidationError>& errors) {
  std::cerr << file << ": " << errors.size() << " error(s)\n";
  for (const ValidationError& error : errors) std::cerr << "  " << to_string(error) << "\n";
}

std::optional<Plan> read_optimal_plan(const std::string& plan_path) {
  PlanReadResult read = read_plan_input(plan_path);
  if (!read.plan) {
    print_errors(plan_path, read.errors);
    return std::nullopt;
  }
  if (!read.plan->ok()) {
    std::cerr << plan_path << ": plan has status \"" << to_string(read.plan->status)
              << "\"; there is no trajectory in it\n";
    return std::nullopt;
  }
  return std::move(read.plan);
}

}  // namespace snapplan::cli
