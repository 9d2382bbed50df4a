#include "snapplan/planner/plan_file.h"

#include "json_fields.h"


namespace snapplan::planner {

using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

namespace {

json vector_json(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

json segment_times_json(const SegmentTimeResult& r) {
  return {{"method", to_string(r.method)},
          {"time_penalty", r.time_penalty},
          {"initial_durations", r.initial_durations},
          {"durations", r.durations},
          {"minimum_durations", r.minimum_durations},
          {"initial_cost", r.initial_cost},
          {"cost", r.cost},
          {"initial_objective", r.initial_objective},
          {"objective", r.objective},
          {"objective_history", r.objective_history},
          {"iterations", r.iterations},
          {"solves", r.solves},
          {"converged", r.converged}};
}

SegmentTimeResult read_segment_times(Reader& reader, const json& value, const std::string& path) {
  SegmentTimeResult r;
  if (!reader.object(value, path,
                     {"method", "time_penalty", "initial_durations", "durations", "minimum_durations", "initial_cost",
                      "cost", "initial_objective", "objective", "objective_history", "iterations", "solves",
                      "converged"}))
    return r;
  auto field = [&](const char* name) -> const json* {
    if (value.contains(name)) return &value[name];
    reader.error(member_path(path, name), "required field is missing");
    return nullptr;
  };
  if (const json* method = field("method"))
    if (auto name = reader.string(*method, member_path(path, "method"))) {
      if (const auto known = segment_time_method(*name)) r.method = *known;
      else reader.error(member_path(path, "method"), "unknown method \"" + *name + "\"");
    }
  const std::pair<const char*, double*> numbers[] = {{"time_penalty", &r.time_penalty},
                                                     {"initial_cost", &r.initial_cost},
                                                     {"cost", &r.cost},
                                                     {"initial_objective", &r.initial_objective},
                                                     {"objective", &r.objective}};
  for (const auto& [name, target] : numbers)
    if (const json* number = field(name))
      if (auto v = reader.number(*number, member_path(path, name))) *target = *v;
  const std::pair<const char*, std::vector<double>*> lists[] = {{"initial_durations", &r.initial_durations},
                                                                {"durations", &r.durations},
                                                                {"minimum_durations", &r.minimum_durations},
                                                                {"objective_history", &r.objective_history}};
  for (const auto& [name, target] : lists) {
    const json* list = field(name);
    if (!list || !reader.array(*list, member_path(path, name))) continue;
    for (size_t i = 0; i < list->size(); ++i)
      if (auto v = reader.number((*list)[i], index_path(member_path(path, name), i))) target->push_back(*v);
  }
  const std::pair<const char*, int*> integers[] = {{"iterations", &r.iterations}, {"solves", &r.solves}};
  for (const auto& [name, target] : integers)
    if (const json* number = field(name))
      if (auto v = reader.integer(*number, member_path(path, name))) *target = *v;
  if (const json* converged = field("converged"))
    if (auto v = reader.boolean(*converged, member_path(path, "converged"))) r.converged = *v;
  return r;
}

}  // namespace

std::string write_plan_text(const Plan& plan, const PlanFileOptions& options) {
  json root;
  root["format"] = kPlanFormat;
  root["status"] = to_string(plan.status);
  root["message"] = plan.message;
  if (!plan.errors.empty()) {
    json errors = json::array();
    for (const ValidationError& error : plan.errors) errors.push_back({{"path", error.path}, {"reason", error.reason}});
    root["errors"] = errors;
  }
  root["basis"] = {{"coefficients", plan.basis.coefficients},
                   {"minimize_derivative", plan.basis.minimize_derivative},
                   {"yaw_minimize_derivative", plan.basis.yaw_minimize_derivative}};
  root["cost"] = plan.cost;
  root["yaw_cost"] = plan.yaw_cost;
  root["solve_time_s"] = plan.solve_time_s;
  root["statistics"] = {{"variables", plan.statistics.variables},
                        {"constraints", plan.statistics.constraints},
                        {"factorizations", plan.statistics.factorizations},
                        {"refinement_steps", plan.statistics.refinement_steps},
                        {"kkt_residual", plan.statistics.kkt_residual},
                        {"inequalities", plan.statistics.inequalities},
                        {"active_constraints", plan.statistics.active_constraints},
                        {"qp_iterations", plan.statistics.qp_iterations},
                        {"reused_solutions", plan.statistics.reused_solutions}};
  if (!plan.statistics.qp_solver.empty()) root["statistics"]["qp_solver"] = plan.statistics.qp_solver;
  json vehicles = json::array();
  for (const VehiclePlan& vehicle : plan.vehicles) {
    json segments = json::array();
    const PiecewisePolynomial& x = vehicle.axis(Axis::kX);
    for (int w = 0; w < x.segment_count(); ++w) {
      json segment = {{"t0", x.knots()[w]}, {"t1", x.knots()[w + 1]}};
      for (int axis = 0; axis < kAxisCount; ++axis)
        segment[axis_name(axis)] = vector_json(vehicle.axes[axis].coefficients(w));
      if (options.monomial) {
        json monomial;
        for (int axis = 0; axis < kAxisCount; ++axis)
          monomial[axis_name(axis)] = vector_json(vehicle.axes[axis].monomial_coefficients(w));
        segment["monomial"] = monomial;
      }
      segments.push_back(segment);
    }
    vehicles.push_back({{"id", vehicle.id},
                        {"model", vehicle.model},
                        {"cost", vehicle.cost},
                        {"yaw_cost", vehicle.yaw_cost},
                        {"segments", segments}});
    const ConstraintViolations& v = vehicle.constraint_violation;
    if (v.corridor || v.polytope || v.derivative_bound) {
      json violations = json::object();
      if (v.corridor) violations["corridor"] = *v.corridor;
      if (v.polytope) violations["polytope"] = *v.polytope;
      if (v.derivative_bound) violations["derivative_bound"] = *v.derivative_bound;
      vehicles.back()["constraint_violation"] = violations;
    }
    if (vehicle.segment_times) vehicles.back()["segment_times"] = segment_times_json(*vehicle.segment_times);
  }
  root["vehicles"] = vehicles;
  return root.dump(2) + "\n";
}

PlanReadResult read_plan_text(std::string_view text) {
  PlanReadResult result;
  const auto document = json_fields::parse_strict(text, result.errors);
  if (!document) return result;
  Reader reader(result.errors);
  const json& root = *document;
  if (!reader.object(root, "", {"format", "status", "message", "errors", "basis", "cost", "yaw_cost",
                                "solve_time_s", "statistics", "vehicles"}))
    return result;
  auto required = [&](const json& object, const std::string& path, const char* name) -> const json* {
    if (object.contains(name)) return &object[name];
    reader.error(member_path(path, name), "required field is missing");
    return nullptr;
  };
  auto read_number = [&reader](const json& value, const std::string& path, double& target) {
    const auto number = reader.number(value, path);
    if (number) target = *number;
    return number.has_value();
  };
  Plan plan;
  if (const json* format = required(root, "", "format"))
    if (auto value = reader.string(*format, "format"); value && *value != kPlanFormat)
      reader.error("format", "unknown format \"" + *value + "\" (this version reads \"" +
                                 std::string(kPlanFormat) + "\")");
  if (const json* status = required(root, "", "status")) {
    if (auto value = reader.string(*status, "status")) {
      bool known = false;
      for (PlanStatus s : {PlanStatus::kNotRun, PlanStatus::kOptimal, PlanStatus::kInvalid,
                           PlanStatus::kSolverFailed, PlanStatus::kInfeasible})
        if (*value == to_string(s)) {
          plan.status = s;
          known = true;
        }
      if (!known) reader.error("status", "unknown status \"" + *value + "\"");
    }
  }
  if (root.contains("message"))
    if (auto value = reader.string(root["message"], "message")) plan.message = *value;
  const std::pair<const char*, double*> numbers[] = {
      {"cost", &plan.cost}, {"yaw_cost", &plan.yaw_cost}, {"solve_time_s", &plan.solve_time_s}};
  for (const auto& [name, target] : numbers)
    if (root.contains(name))
      if (auto value = reader.number(root[name], name)) *target = *value;
  if (const json* basis = required(root, "", "basis")) {
    if (reader.object(*basis, "basis", {"coefficients", "minimize_derivative", "yaw_minimize_derivative"})) {
      const std::pair<const char*, int*> integers[] = {
          {"coefficients", &plan.basis.coefficients},
          {"minimize_derivative", &plan.basis.minimize_derivative},
          {"yaw_minimize_derivative", &plan.basis.yaw_minimize_derivative}};
      for (const auto& [name, target] : integers)
        if (const json* field = required(*basis, "basis", name))
          if (auto value = reader.integer(*field, member_path("basis", name))) *target = *value;
      for (int axis = 0; axis < kAxisCount; ++axis) {
        const int k = plan.basis.minimized_derivative(axis);
        if (k < 1 || plan.basis.coefficients <= k || plan.basis.coefficients > kMaxCoefficients) {
          reader.error("basis", "coefficients and minimised derivatives do not describe a valid basis");
          break;
        }
      }
    }
  }
  const json* vehicles = required(root, "", "vehicles");
  if (reader.error_count() > 0 || !vehicles || !reader.array(*vehicles, "vehicles")) return result;
  for (size_t v = 0; v < vehicles->size(); ++v) {
    const std::string path = index_path("vehicles", v);
    const json& entry = (*vehicles)[v];
    if (!reader.object(entry, path, {"id", "model", "cost", "yaw_cost", "segments", "constraint_violation", "segment_times"}))
      continue;
    VehiclePlan vehicle;
    if (const json* id = required(entry, path, "id"))
      if (auto value = reader.string(*id, member_path(path, "id"))) vehicle.id = *value;
    if (entry.contains("model"))
      if (auto value = reader.string(entry["model"], member_path(path, "model"))) vehicle.model = *value;
    if (entry.contains("cost"))
      if (auto value = reader.number(entry["cost"], member_path(path, "cost"))) vehicle.cost = *value;
    if (entry.contains("yaw_cost"))
      if (auto value = reader.number(entry["yaw_cost"], member_path(path, "yaw_cost"))) vehicle.yaw_cost = *value;
    if (entry.contains("constraint_violation")) {
      const json& violations = entry["constraint_violation"];
      const std::string vpath = member_path(path, "constraint_violation");
      if (reader.object(violations, vpath, {"corridor", "polytope", "derivative_bound"})) {
        ConstraintViolations& v = vehicle.constraint_violation;
        const std::pair<const char*, std::optional<double>*> kinds[] = {
            {"corridor", &v.corridor}, {"polytope", &v.polytope}, {"derivative_bound", &v.derivative_bound}};
        for (const auto& [name, target] : kinds)
          if (violations.contains(name))
            if (auto value = reader.number(violations[name], member_path(vpath, name))) *target = *value;
      }
    }
    if (entry.contains("segment_times"))
      vehicle.segment_times = read_segment_times(reader, entry["segment_times"], member_path(path, "segment_times"));
    const json* segments = required(entry, path, "segments");
    const std::string segments_path = member_path(path, "segments");
    if (!segments || !reader.array(*segments, segments_path)) continue;
    if (segments->empty()) {
      reader.error(segments_path, "needs at least one segment");
      continue;
    }
    const size_t errors_before = reader.error_count();
    std::vector<double> knots;
    std::vector<std::vector<Eigen::VectorXd>> coefficients(kAxisCount);
    for (size_t w = 0; w < segments->size(); ++w) {
      const std::string spath = index_path(segments_path, w);
      const json& segment = (*segments)[w];
      if (!reader.object(segment, spath, {"t0", "t1", "x", "y", "z", "yaw", "monomial"})) continue;
      const json* t0 = required(segment, spath, "t0");
      const json* t1 = required(segment, spath, "t1");
      double start = 0.0, end = 0.0;
      const bool times_ok = t0 && t1 && read_number(*t0, member_path(spath, "t0"), start) &&
                            read_number(*t1, member_path(spath, "t1"), end);
      if (times_ok) {
        if (w == 0) knots.push_back(start);
        else if (!knots.empty() && start != knots.back())
          reader.error(member_path(spath, "t0"), "must equal the previous segment's t1");
        if (!(end > start)) reader.error(member_path(spath, "t1"), "must be greater than t0");
        knots.push_back(end);
      }
      for (int axis = 0; axis < kAxisCount; ++axis) {
        const json* values = required(segment, spath, axis_name(axis));
        const std::string apath = member_path(spath, axis_name(axis));
        if (!values || !reader.array(*values, apath)) continue;
        if (static_cast<int>(values->size()) != plan.basis.coefficients) {
          reader.error(apath, "must hold basis.coefficients = " + std::to_string(plan.basis.coefficients) +
                                  " numbers, got " + std::to_string(values->size()));
          continue;
        }
        Eigen::VectorXd c(plan.basis.coefficients);
        for (int i = 0; i < c.size(); ++i)
          if (auto value = reader.number((*values)[i], index_path(apath, i))) c[i] = *value;
        coefficients[axis].push_back(c);
      }
    }
    if (reader.error_count() != errors_before) continue;
    for (int axis = 0; axis < kAxisCount; ++axis)
      vehicle.axes.emplace_back(LegendreBasis::get(plan.basis.coefficients, plan.basis.minimized_derivative(axis)),
                                knots, std::move(coefficients[axis]));
    plan.vehicles.push_back(std::move(vehicle));
  }
  if (result.errors.empty()) result.plan = std::move(plan);
  return result;
}

PlanReadResult read_plan_file(const std::filesystem::path& path) {
  const auto text = json_fields::read_file_text(path);
  if (!text) return {std::nullopt, {{"", "cannot read plan file " + path.string()}}};
  return read_plan_text(*text);
}

}  // namespace snapplan::planner
