// The `snapplan` command line: plan problem files offline, validate them, sample, scale and
// fly plans, and plan through a snapplan-server (call, when built with the service). Exit
// codes: cli_support.h.
#include "cli_support.h"
#if SNAPPLAN_WITH_SERVICE
#include "call_command.h"
#endif

#include "snapplan/planner/analysis/flight_simulator.h"
#include "snapplan/planner/analysis/plan_scaling.h"
#include "snapplan/planner/io/export_formats.h"
#include "snapplan/planner/io/output_file.h"
#include "snapplan/planner/io/sampling.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/validation.h"
#include "snapplan/planner/model/yaw.h"
#include "snapplan/planner/polynomial/polynomial_scaling.h"
#include "snapplan/planner/views/dynamics.h"
#include "snapplan/planner/views/plot.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace {

using namespace snapplan::planner;
using namespace snapplan::cli;

int run_plan(const std::string& problem_path, const std::string& output, bool monomial, bool quiet,
             const PlanOptions& options) {
  const ProblemReadResult read = read_problem_input(problem_path);
  if (!read.problem) {
    print_errors(problem_path, read.errors);
    return kExitInvalidInput;
  }
  const Plan plan = plan_keyframes(*read.problem, options);
  if (plan.status == PlanStatus::kUnsafe || plan.status == PlanStatus::kCollision ||
      plan.status == PlanStatus::kUnflyable) {
    // §6.3.3: the caller keeps its current plan; the file holds both safety checks. A
    // collision: the file holds the plan and where its shape hits, for diagnosis; so does an
    // unflyable plan, with its feasibility report.
    std::cerr << problem_path << ": " << plan.report();
    const int code = plan.status == PlanStatus::kUnflyable ? kExitNotFlyable : kExitSolveFailed;
    return write_output(output, write_plan_text(plan, {.monomial = monomial})) ? code : kExitOutputFailed;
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
  // What planning would change or suspects (yaw.h), as the plan's warnings would say.
  for (const YawMove& move : planned_yaws(*read.problem))
    if (move.note) std::cerr << "warning: " << to_string(*move.note) << "\n";
  for (const ValidationError& warning : yaw_warnings(*read.problem))
    std::cerr << "warning: " << to_string(warning) << "\n";
  size_t keyframes = 0;
  for (const Vehicle& vehicle : read.problem->vehicles) keyframes += vehicle.keyframes.size();
  std::cout << problem_path << ": valid, " << read.problem->vehicles.size() << " vehicle(s), " << keyframes
            << " keyframe(s)\n";
  return 0;
}

// Each vehicle's model from the plan, or nullopt after printing why not.
std::optional<std::vector<VehicleModel>> plan_models(const std::string& plan_path, const Plan& plan) {
  PlanModels models = vehicle_models(plan);
  if (!models.errors.empty()) {
    print_errors(plan_path, models.errors);
    return std::nullopt;
  }
  return std::move(models.models);
}

int run_sample(const std::string& plan_path, double rate, bool dynamics, const std::string& output) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  std::optional<std::vector<VehicleModel>> models;
  if (dynamics && !(models = plan_models(plan_path, *plan))) return kExitInvalidInput;
  std::optional<ExtraColumns> extra;
  if (models) extra = dynamics_columns(*plan, *models);
  std::ostringstream csv;
  try {
    write_samples_csv(*plan, rate, csv, extra ? &*extra : nullptr);
  } catch (const std::invalid_argument& e) {
    std::cerr << "--rate " << rate << ": " << e.what() << "\n";
    return kExitInvalidInput;
  }
  return write_output(output, csv.str()) ? 0 : kExitOutputFailed;
}

// Per-vehicle formats with several vehicles: one file per vehicle, <stem>.<id><extension>.
std::string vehicle_file(const std::string& output, const ExportResult& result, const ExportedFile& file) {
  if (result.files.size() == 1 || file.vehicle.empty()) return output;
  const std::filesystem::path path(output);
  return (path.parent_path() / (path.stem().string() + "." + file.vehicle + path.extension().string()))
      .string();
}

int run_export(const std::string& plan_path, const std::string& format_name, const std::string& output,
               const ExportOptions& options) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  const ExportFormat format = *export_format_named(format_name);  // CLI11 checked the name
  const ExportResult result = export_plan(*plan, format, options);
  if (!result.ok()) {
    std::cerr << plan_path << ": " << result.error << "\n";
    return kExitSolveFailed;
  }
  if (output == "-" && result.files.size() > 1) {
    std::cerr << plan_path << ": " << result.files.size() << " vehicles need one file each: give -o FILE\n";
    return kExitInvalidInput;
  }
  std::ostream& log = output == "-" ? std::cerr : std::cout;
  for (const ExportedFile& file : result.files) {
    const std::string path = vehicle_file(output, result, file);
    if (!write_output(path, file.text)) return kExitOutputFailed;
    if (output != "-")
      log << "wrote " << path << (file.vehicle.empty() ? "" : " (" + file.vehicle + ")") << "\n";
  }
  if (result.refitted_segments > 0)
    log << "refitted " << result.refitted_segments << " segment(s) to degree 7 in " << result.refit_pieces
        << " more piece(s): deviation " << result.position_deviation << " m, " << result.yaw_deviation
        << " rad (checked at " << options.deviation_samples + 1 << " times per piece)\n";
  if (result.most_pieces > kCrazyflieMemoryPieces)
    log << "warning: " << result.most_pieces
        << " pieces for one vehicle; the Crazyflie's trajectory memory holds " << kCrazyflieMemoryPieces
        << "\n";
  if (result.split_pieces > 0)
    log << "split long segments into " << result.split_pieces << " more piece(s) of at most "
        << options.max_piece_duration << " s\n";
  return 0;
}

int run_plot(const std::string& plan_path, const std::string& problem_path, const std::string& output) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  const auto models = plan_models(plan_path, *plan);
  if (!models) return kExitInvalidInput;
  std::optional<Problem> problem;
  if (!problem_path.empty()) {
    ProblemReadResult read = read_problem_input(problem_path);
    if (!read.problem) {
      print_errors(problem_path, read.errors);
      return kExitInvalidInput;
    }
    problem = std::move(read.problem);
  }
  const bool html = output.size() >= 5 && (output.ends_with(".html") || output.ends_with(".htm"));
  const std::string picture =
      plot_plan(*plan, *models, problem ? &*problem : nullptr, html ? PlotFormat::kHtml : PlotFormat::kSvg);
  return write_output(output, picture) ? 0 : kExitOutputFailed;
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

// fly --max-error: every flight within the error bound and never saturated, else exit 6.
int judge_flights(const std::vector<std::string>& ids, const std::vector<FlightResult>& flights,
                  double max_error) {
  int code = 0;
  for (size_t v = 0; v < flights.size(); ++v) {
    if (flights[v].max_error > max_error) {
      std::cerr << ids[v] << ": tracking error " << flights[v].max_error
                << " m at t = " << flights[v].max_error_time << " s exceeds --max-error " << max_error
                << " m\n";
      code = kExitNotFlyable;
    }
    if (flights[v].saturation_time > 0.0) {
      std::cerr << ids[v] << ": a rotor command was clamped to its range for " << flights[v].saturation_time
                << " s\n";
      code = kExitNotFlyable;
    }
  }
  return code;
}

int run_fly(const std::string& plan_path, double rate, const std::string& csv_path, double max_error) {
  const auto plan = read_optimal_plan(plan_path);
  if (!plan) return kExitInvalidInput;
  const auto models = plan_models(plan_path, *plan);
  if (!models) return kExitInvalidInput;
  std::vector<std::string> ids;
  std::vector<FlightResult> flights;
  for (size_t v = 0; v < plan->vehicles.size(); ++v) {
    const VehiclePlan& vehicle = plan->vehicles[v];
    const VehicleModel& model = (*models)[v];
    flights.push_back(simulate_flight(vehicle, model, {.rate_hz = rate, .record = !csv_path.empty()}));
    ids.push_back(vehicle.id);
    std::cout << vehicle.id << " (" << model.name << ", closed loop at " << rate
              << " Hz, thesis 2.3.3 controller with motor-lag feed-forward):\n";
    std::istringstream lines(flights.back().report());
    for (std::string line; std::getline(lines, line);) std::cout << "  " << line << "\n";
  }
  if (!csv_path.empty()) {
    std::ostringstream csv;
    write_flight_csv(ids, flights, csv);
    if (!write_output(csv_path, csv.str())) return kExitOutputFailed;
  }
  return max_error > 0.0 ? judge_flights(ids, flights, max_error) : 0;
}

// Every option of every subcommand (CLI11 writes into these).
struct Arguments {
  std::string problem_path, output = "-", plan_path;
  bool monomial = false, quiet = false, require_feasible = false, dynamics = false;
  double fit_margin = 0.0;  // --fit-limits [MARGIN]: 0 when absent
  double max_error = 0.0;   // fly --max-error: 0 when absent
  double rate = 100.0;
  std::string format = "crazyflie";
  ExportOptions export_options;
  std::string solver = "auto";
  double log_interval = 1.0;
  double alpha = 1.0;
  std::string csv_path;
  double fly_rate = 1000.0;

  PlanOptions plan_options() const {
    return {.backend = solver == "ipopt"        ? QpBackend::kIpopt
                       : solver == "active-set" ? QpBackend::kActiveSet
                                                : QpBackend::kAuto,
            .fit_limits = fit_margin > 0.0,
            .limit_margin = fit_margin > 0.0 ? fit_margin : 1.0,
            .require_feasible = require_feasible,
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
  plan->add_option("--solver", a.solver,
                   "QP solver for problems with inequalities: auto (our sparse active set, at every size), "
                   "active-set (the same), ipopt")
      ->check(CLI::IsMember({"auto", "active-set", "ipopt"}))
      ->capture_default_str();
  plan->add_option(
          "--log-interval", a.log_interval,
          "seconds between the obstacle search's progress lines on stderr (and one per new incumbent)")
      ->check(kPositive)
      ->capture_default_str();
  add_fit_limits_option(*plan, a.fit_margin);
  plan->add_flag(
      "--require-feasible", a.require_feasible,
      "a plan the vehicle cannot be shown to fly (feasibility infeasible or undetermined) is status "
      "unflyable, exit 6, naming the limit (the file is written for diagnosis)");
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
  sample->add_flag(
      "--dynamics", a.dynamics,
      "add thrust (N), tilt (rad), body rates p,q,r (rad/s), moments u2..u4 (N m) and the four rotor "
      "speeds (rpm; negative: unreachable) through the flatness map");
  return sample;
}

CLI::App* add_export_command(CLI::App& app, Arguments& a) {
  CLI::App* exporter = app.add_subcommand(
      "export",
      "Write a plan in another tool's format (docs/file-formats.md): crazyflie (Crazyswarm "
      "uav_trajectories CSV), eth-yaml (mav_trajectory_generation), monomial-json, csv");
  exporter->add_option("plan", a.plan_path, "plan file; - for stdin")->required();
  exporter->add_option("-f,--format", a.format, "output format")
      ->check(CLI::IsMember({"crazyflie", "eth-yaml", "monomial-json", "csv"}))
      ->capture_default_str();
  exporter
      ->add_option("-o,--output", a.output,
                   "file to write; - for stdout; with several vehicles, crazyflie and eth-yaml write "
                   "<stem>.<id><extension> per vehicle")
      ->capture_default_str();
  exporter
      ->add_option("--max-deviation", a.export_options.max_deviation,
                   "crazyflie: refuse a refit to degree 7 that moves the path further than this (m, rad)")
      ->check(kPositive)
      ->capture_default_str();
  exporter
      ->add_option("--max-piece-duration", a.export_options.max_piece_duration,
                   "crazyflie: split longer segments exactly into pieces at most this long (s)")
      ->check(kPositive)
      ->capture_default_str();
  return exporter;
}

CLI::App* add_plot_command(CLI::App& app, Arguments& a) {
  CLI::App* plot = app.add_subcommand(
      "plot",
      "Draw a plan: top and side views, and time profiles against the vehicle's limits (SVG or HTML)");
  plot->add_option("plan", a.plan_path, "plan file; - for stdin")->required();
  plot->add_option("-o,--output", a.output,
                   "picture to write: .svg, or .html for a page; - for SVG on stdout")
      ->capture_default_str();
  plot->add_option(
      "-p,--problem", a.problem_path,
      "the plan's problem file, to draw its corridors, polytopes, obstacles and collision steps");
  return plot;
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
  fly->add_option("--max-error", a.max_error,
                  "exit 6 when a vehicle's tracking error exceeds this (m) or a rotor command saturates")
      ->check(kPositive);
  return fly;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"snapplan: minimum-snap trajectory planning for quadrotors (Legendre-basis plans)"};
  app.set_version_flag("--version", "snapplan " SNAPPLAN_VERSION);
  app.footer(kExitCodes);
  app.require_subcommand(1);
  Arguments a;
  CLI::App* planner = add_plan_command(app, a);
  CLI::App* validate = add_validate_command(app, a);
  add_sample_command(app, a);
  CLI::App* scale = add_scale_command(app, a);
  CLI::App* fly = add_fly_command(app, a);
  CLI::App* exporter = add_export_command(app, a);
  CLI::App* plot = add_plot_command(app, a);
#if SNAPPLAN_WITH_SERVICE
  const Command call = add_call_command(app);
#endif
  CLI11_PARSE(app, argc, argv);
  // Bad input never reaches here as an exception (it is validated); anything that does is a
  // defect, reported as such rather than as a crash.
  try {
    if (scale->parsed()) return run_scale(a.plan_path, a.alpha, a.output);
    if (planner->parsed()) return run_plan(a.problem_path, a.output, a.monomial, a.quiet, a.plan_options());
    if (validate->parsed()) return run_validate(a.problem_path);
    if (fly->parsed()) return run_fly(a.plan_path, a.fly_rate, a.csv_path, a.max_error);
#if SNAPPLAN_WITH_SERVICE
    if (call.app->parsed()) return call.run();
#endif
    if (exporter->parsed()) return run_export(a.plan_path, a.format, a.output, a.export_options);
    if (plot->parsed()) return run_plot(a.plan_path, a.problem_path, a.output);
    return run_sample(a.plan_path, a.rate, a.dynamics, a.output);
  } catch (const std::exception& e) {
    std::cerr << "snapplan: internal error (please report): " << e.what() << "\n";
    return kExitInternalError;
  }
}
