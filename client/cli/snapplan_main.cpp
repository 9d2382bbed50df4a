// The `snapplan` command line: plan problem files offline, validate them, sample, scale and
// fly plans, and plan through a snapplan-server (call).
//
// Exit codes (kExitCodes, printed by --help): 0 success; 2 invalid input (a file that is
// missing, malformed or fails validation); 3 no plan (infeasible constraints, a failed solve,
// or an unsafe or colliding plan, written for diagnosis); 4 a file could not be written; 5 an
// internal error; a bad command line gets CLI11's message and its code (≥ 100).
#include "snapplan/client/client.h"
#include "snapplan/planner/analysis/flight_simulator.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/io/output_file.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/io/sampling.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <future>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace {

using namespace snapplan::planner;

constexpr int kExitInvalidInput = 2;
constexpr int kExitSolveFailed = 3;
constexpr int kExitOutputFailed = 4;
constexpr int kExitInternalError = 5;

constexpr const char* kExitCodes =
    "Exit codes: 0 success; 2 invalid input (a file missing, malformed or failing validation, or a bad "
    "value); 3 no plan (infeasible, a failed solve, unsafe or colliding: the file is written for "
    "diagnosis); 4 a file could not be written; 5 internal error; >= 100 a bad command line.";

// The whole of standard input ("-") or of a file; nullopt when it cannot be read.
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

// A number > 0, said plainly ("must be positive") rather than as a range up to DBL_MAX.
const CLI::Validator kPositive(
    [](std::string& text) {
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !(value > 0.0) || !std::isfinite(value))
        return "must be a positive number, got " + text;
      return std::string();
    },
    "POSITIVE");

void print_errors(const std::string& file, const std::vector<ValidationError>& errors) {
  std::cerr << file << ": " << errors.size() << " error(s)\n";
  for (const ValidationError& error : errors) std::cerr << "  " << to_string(error) << "\n";
}

int run_plan(const std::string& problem_path, const std::string& output, bool monomial, bool quiet,
             const PlanOptions& options) {
  const ProblemReadResult read = read_problem_input(problem_path);
  if (!read.problem) {
    print_errors(problem_path, read.errors);
    return kExitInvalidInput;
  }
  const Plan plan = plan_keyframes(*read.problem, options);
  if (plan.status == PlanStatus::kUnsafe || plan.status == PlanStatus::kCollision) {
    // §6.3.3: the caller keeps its current plan; the file holds both safety checks. A
    // collision: the file holds the plan and where its shape hits, for diagnosis.
    std::cerr << problem_path << ": " << plan.report();
    return write_output(output, write_plan_text(plan, {.monomial = monomial})) ? kExitSolveFailed
                                                                               : kExitOutputFailed;
  }
  if (!plan.ok()) {
    std::cerr << problem_path << ": " << plan.report();
    return plan.status == PlanStatus::kInvalid ? kExitInvalidInput : kExitSolveFailed;  // incl. infeasible
  }
  if (!write_output(output, write_plan_text(plan, {.monomial = monomial}))) return kExitOutputFailed;
  if (!quiet) {
    std::ostream& log = output == "-" ? std::cerr : std::cout;
    log << plan.report();
    if (output != "-") log << "  wrote " << output << "\n";
  }
  return 0;
}

int run_validate(const std::string& problem_path) {
  const ProblemReadResult read = read_problem_input(problem_path);
  if (!read.problem) {
    print_errors(problem_path, read.errors);
    return kExitInvalidInput;
  }
  size_t keyframes = 0;
  for (const Vehicle& vehicle : read.problem->vehicles) keyframes += vehicle.keyframes.size();
  std::cout << problem_path << ": valid, " << read.problem->vehicles.size() << " vehicle(s), " << keyframes
            << " keyframe(s)\n";
  return 0;
}

// A plan file with status optimal, or nullopt after printing why not.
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

int run_sample(const std::string& plan_path, double rate, const std::string& output) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  std::ostringstream csv;
  try {
    write_samples_csv(*plan, rate, csv);
  } catch (const std::invalid_argument& e) {
    std::cerr << "--rate " << rate << ": " << e.what() << "\n";
    return kExitInvalidInput;
  }
  return write_output(output, csv.str()) ? 0 : kExitOutputFailed;
}

int run_scale(const std::string& plan_path, double alpha, const std::string& output) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  if (!(alpha > 0.0) || !std::isfinite(alpha)) {
    std::cerr << "--time " << alpha << ": the time scale must be positive and finite\n";
    return kExitInvalidInput;
  }
  const Plan scaled = time_scaled(*plan, alpha);
  if (!write_output(output, write_plan_text(scaled))) return kExitOutputFailed;
  std::cerr << scaled.message << ": cost " << plan->cost << " -> " << scaled.cost << "\n";
  return 0;
}

// Plans through a snapplan-server; the plan file is the one the server wrote for the reply
// (the file `snapplan plan` writes; timings aside, the same text). With `stream`, every
// better incumbent of the obstacle search is reported on stderr as it arrives.
int run_call(const std::string& problem_path, const std::string& output, uint32_t domain, double deadline,
             double timeout, bool stream) {
  const ProblemReadResult read = read_problem_input(problem_path);
  if (!read.problem) {
    print_errors(problem_path, read.errors);
    return kExitInvalidInput;
  }
  snapplan::client::Client client(domain, "snapplan-call-" + std::to_string(getpid()));
  std::promise<snapplan::client::CallResult> final_result;
  client.plan_async(*read.problem,
                    {.timeout = std::chrono::milliseconds(static_cast<long>(timeout * 1e3)),
                     .deadline_s = deadline,
                     .stream = stream,
                     .include_plan_file = true},
                    [&](const snapplan::client::CallResult& reply) {
                      if (reply.is_final) return final_result.set_value(reply);
                      std::cerr << "incumbent " << reply.incumbent << ": cost " << reply.plan->cost
                                << ", bound " << reply.bound << ", gap " << 100.0 * reply.gap << "% ("
                                << reply.plan->message << ")\n";
                    });
  const snapplan::client::CallResult result = final_result.get_future().get();
  if (!result.replied) {
    std::cerr << problem_path << ": " << result.error << "\n";
    return kExitSolveFailed;
  }
  if (!result.plan) {
    std::cerr << problem_path << ": server " << result.server_id << " replied status "
              << snapplan::idl::to_string(result.status) << ": " << result.error << "\n";
    return kExitSolveFailed;
  }
  const Plan& plan = *result.plan;
  if (plan.vehicles.empty() && plan.status == PlanStatus::kTimeout) {  // before any plan
    std::cerr << problem_path << ": " << to_string(plan.status) << ": " << plan.message << " (server "
              << result.server_id << ")\n";
    return kExitSolveFailed;
  }
  if (plan.status == PlanStatus::kInvalid) {
    print_errors(problem_path + " (server " + result.server_id + ")", plan.errors);
    return kExitInvalidInput;
  }
  if (result.plan_file.empty()) {  // no trajectory: the reason
    std::cerr << problem_path << ": " << plan.brief() << " (server " << result.server_id << ")\n";
    return kExitSolveFailed;
  }
  if (!write_output(output, result.plan_file)) return kExitOutputFailed;
  // The summary `snapplan plan` prints, from the file the server wrote.
  const PlanReadResult written = read_plan_text(result.plan_file);
  const bool ok = plan.ok();  // unsafe and collision plans are written for diagnosis, exit 3
  std::ostream& log = output == "-" || !ok ? std::cerr : std::cout;
  log << (written.plan ? written.plan->report() : plan.brief() + "\n");
  log << "  planned by server " << result.server_id;
  if (output != "-") log << ", wrote " << output;
  log << "\n";
  return ok ? 0 : kExitSolveFailed;
}

int run_fly(const std::string& plan_path, double rate, const std::string& csv_path) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  std::vector<std::string> ids;
  std::vector<FlightResult> flights;
  for (size_t v = 0; v < plan->vehicles.size(); ++v) {
    const VehiclePlan& vehicle = plan->vehicles[v];
    const std::string path = "vehicles[" + std::to_string(v) + "]";
    VehicleModel model;
    try {
      model = vehicle_model(vehicle.model, vehicle.parameters);
    } catch (const std::invalid_argument& e) {
      std::cerr << plan_path << ": " << path << ".model: " << e.what() << "\n";
      return kExitInvalidInput;
    }
    if (const auto errors = model.validate(path + ".parameters"); !errors.empty()) {
      print_errors(plan_path, errors);
      return kExitInvalidInput;
    }
    flights.push_back(simulate_flight(vehicle, model, {.rate_hz = rate, .record = !csv_path.empty()}));
    ids.push_back(vehicle.id);
    std::cout << vehicle.id << " (" << model.name << ", closed loop at " << rate
              << " Hz, thesis 2.3.3 controller):\n";
    std::istringstream lines(flights.back().report());
    for (std::string line; std::getline(lines, line);) std::cout << "  " << line << "\n";
  }
  if (csv_path.empty()) return 0;
  std::ostringstream csv;
  write_flight_csv(ids, flights, csv);
  return write_output(csv_path, csv.str()) ? 0 : kExitOutputFailed;
}

// Every option of every subcommand (CLI11 writes into these).
struct Arguments {
  std::string problem_path, output = "-", plan_path;
  bool monomial = false, quiet = false, fit_limits = false, stream = false;
  double rate = 100.0;
  std::string solver = "auto";
  double log_interval = 1.0;
  double alpha = 1.0;
  std::string csv_path;
  double fly_rate = 1000.0;
  uint32_t domain = 0;
  double deadline = 0.0, timeout = 30.0;

  PlanOptions plan_options() const {
    return {.backend = solver == "ipopt"        ? QpBackend::kIpopt
                       : solver == "active-set" ? QpBackend::kActiveSet
                                                : QpBackend::kAuto,
            .fit_limits = fit_limits,
            .search_log = quiet ? nullptr : &std::cerr,
            .search_log_interval_s = log_interval};
  }
};

CLI::App* add_plan_command(CLI::App& app, Arguments& a) {
  CLI::App* plan = app.add_subcommand("plan", "Solve a problem file (snapplan.problem/1) and write the plan");
  plan->add_option("problem", a.problem_path, "problem file; - for stdin")->required();
  plan->add_option("-o,--output", a.output, "plan file to write (snapplan.plan/1); - for stdout")
      ->capture_default_str();
  plan->add_flag("--monomial", a.monomial, "also write power-basis coefficients per segment");
  plan->add_flag("-q,--quiet", a.quiet, "print nothing on success");
  plan->add_option(
          "--solver", a.solver,
          "QP solver for problems with inequalities: auto (active-set up to 1200 variables, then ipopt), "
          "active-set, ipopt")
      ->check(CLI::IsMember({"auto", "active-set", "ipopt"}))
      ->capture_default_str();
  plan->add_option(
          "--log-interval", a.log_interval,
          "seconds between the obstacle search's progress lines on stderr (and one per new incumbent)")
      ->check(kPositive)
      ->capture_default_str();
  plan->add_flag(
      "--fit-limits", a.fit_limits,
      "slow each vehicle's plan by its minimal feasible time scale when that is above 1 (exact time "
      "scaling; a feasible plan is not sped up)");
  return plan;
}

CLI::App* add_validate_command(CLI::App& app, Arguments& a) {
  CLI::App* validate =
      app.add_subcommand("validate", "Check a problem file; list every error with its JSON path");
  validate->add_option("problem", a.problem_path, "problem file; - for stdin")->required();
  return validate;
}

CLI::App* add_sample_command(CLI::App& app, Arguments& a) {
  CLI::App* sample = app.add_subcommand("sample", "Sample a plan file at a fixed rate into CSV");
  sample->add_option("plan", a.plan_path, "plan file; - for stdin")->required();
  sample->add_option("-r,--rate", a.rate, "samples per second")->check(kPositive)->capture_default_str();
  sample->add_option("-o,--output", a.output, "CSV file to write; - for stdout")->capture_default_str();
  return sample;
}

CLI::App* add_scale_command(CLI::App& app, Arguments& a) {
  CLI::App* scale = app.add_subcommand(
      "scale", "Time-scale a plan exactly (t -> alpha t, no re-solve; cost x alpha^(1-2k))");
  scale->add_option("plan", a.plan_path, "plan file; - for stdin")->required();
  scale->add_option("-t,--time", a.alpha, "time scale alpha > 0 (2 = twice as slow)")->required();
  scale->add_option("-o,--output", a.output, "plan file to write; - for stdout")->capture_default_str();
  return scale;
}

CLI::App* add_fly_command(CLI::App& app, Arguments& a) {
  CLI::App* fly = app.add_subcommand("fly",
                                     "Fly a plan file in closed loop (thesis model 2.1-2.2 with motor lag "
                                     "and rotor limits, controller 2.3.3)");
  fly->add_option("plan", a.plan_path, "plan file; - for stdin")->required();
  fly->add_option("-r,--rate", a.fly_rate, "control and integration rate, Hz")
      ->check(CLI::Range(500.0, 1e6))
      ->capture_default_str();
  fly->add_option("--csv", a.csv_path, "write the flown trajectory as CSV to this file (- for stdout)");
  return fly;
}

CLI::App* add_call_command(CLI::App& app, Arguments& a) {
  CLI::App* call = app.add_subcommand(
      "call",
      "Plan a problem file through a snapplan-server on DDS (loopback-only unless CYCLONEDDS_URI is set)");
  call->add_option("problem", a.problem_path, "problem file; - for stdin")->required();
  call->add_option("-o,--output", a.output, "plan file to write; - for stdout")->capture_default_str();
  call->add_option("-d,--domain", a.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  call->add_option("--deadline", a.deadline, "seconds the server may take (0: its default)")
      ->check(CLI::NonNegativeNumber);
  call->add_option("--timeout", a.timeout, "seconds to wait for the final reply, retries included")
      ->check(kPositive)
      ->capture_default_str();
  call->add_flag("--stream", a.stream, "report each better incumbent of the obstacle search as it arrives");
  return call;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"snapplan: minimum-snap trajectory planning for quadrotors (Legendre-basis plans)"};
  app.set_version_flag("--version", "snapplan " SNAPPLAN_VERSION);
  app.footer(kExitCodes);
  app.require_subcommand(1);
  Arguments a;
  CLI::App* plan = add_plan_command(app, a);
  CLI::App* validate = add_validate_command(app, a);
  add_sample_command(app, a);
  CLI::App* scale = add_scale_command(app, a);
  CLI::App* fly = add_fly_command(app, a);
  CLI::App* call = add_call_command(app, a);
  CLI11_PARSE(app, argc, argv);
  // Bad input never reaches here as an exception (it is validated); anything that does is a
  // defect, reported as such rather than as a crash.
  try {
    if (scale->parsed()) return run_scale(a.plan_path, a.alpha, a.output);
    if (plan->parsed()) return run_plan(a.problem_path, a.output, a.monomial, a.quiet, a.plan_options());
    if (validate->parsed()) return run_validate(a.problem_path);
    if (fly->parsed()) return run_fly(a.plan_path, a.fly_rate, a.csv_path);
    if (call->parsed()) return run_call(a.problem_path, a.output, a.domain, a.deadline, a.timeout, a.stream);
    return run_sample(a.plan_path, a.rate, a.output);
  } catch (const std::exception& e) {
    std::cerr << "snapplan: internal error (please report): " << e.what() << "\n";
    return kExitInternalError;
  }
}
