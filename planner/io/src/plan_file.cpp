#include "snapplan/planner/io/plan_file.h"

#include "json_fields.h"

namespace snapplan::planner {

using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

namespace {

json vector_json(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

// Required members of an object, read with an error for each that is missing or mistyped.
class Fields {
 public:
  Fields(Reader& reader, const json& object, std::string path)
      : reader_(reader), object_(object), path_(std::move(path)) {}
  const json* get(const char* name) {
    if (object_.contains(name)) return &object_[name];
    reader_.error(member_path(path_, name), "required field is missing");
    return nullptr;
  }
  std::string at(const char* name) const { return member_path(path_, name); }
  void number(const char* name, double& target) {
    if (const json* v = get(name))
      if (auto n = reader_.number(*v, at(name))) target = *n;
  }
  void integer(const char* name, int& target) {
    if (const json* v = get(name))
      if (auto n = reader_.integer(*v, at(name))) target = *n;
  }
  void boolean(const char* name, bool& target) {
    if (const json* v = get(name))
      if (auto b = reader_.boolean(*v, at(name))) target = *b;
  }
  void string(const char* name, std::string& target) {
    if (const json* v = get(name))
      if (auto s = reader_.string(*v, at(name))) target = *s;
  }
  void verdict(const char* name, Verdict& target) {
    std::string text;
    if (!object_.contains(name)) return (void)get(name);
    string(name, text);
    if (auto v = verdict_from_string(text))
      target = *v;
    else if (!text.empty())
      reader_.error(at(name), "unknown verdict \"" + text + "\"");
  }

 private:
  Reader& reader_;
  const json& object_;
  std::string path_;
};

json obstacle_search_json(const ObstacleSearch& s) {
  return {{"status", s.status},
          {"n_c", s.n_c},
          {"n_b", s.n_b},
          {"face_binaries", s.face_binaries},
          {"disjunctions", s.disjunctions},
          {"disjunctions_used", s.disjunctions_used},
          {"rounds", s.rounds},
          {"nodes", s.nodes},
          {"qp_iterations", s.qp_iterations},
          {"incumbents", s.incumbents},
          {"time_to_first_s", s.time_to_first_s},
          {"time_to_optimal_s", s.time_to_optimal_s},
          {"time_s", s.time_s},
          {"cost", s.cost},
          {"bound", s.bound},
          {"gap", s.gap}};
}

ObstacleSearch read_obstacle_search(Reader& reader, const json& value, const std::string& path) {
  ObstacleSearch s;
  if (!reader.object(value, path,
                     {"status", "n_c", "n_b", "face_binaries", "disjunctions", "disjunctions_used", "rounds",
                      "nodes", "qp_iterations", "incumbents", "time_to_first_s", "time_to_optimal_s",
                      "time_s", "cost", "bound", "gap"}))
    return s;
  Fields fields(reader, value, path);
  fields.string("status", s.status);
  const std::pair<const char*, int*> counts[] = {{"n_c", &s.n_c},
                                                 {"disjunctions", &s.disjunctions},
                                                 {"disjunctions_used", &s.disjunctions_used},
                                                 {"rounds", &s.rounds},
                                                 {"incumbents", &s.incumbents}};
  for (const auto& [name, target] : counts) fields.integer(name, *target);
  double nodes = 0, iterations = 0, binaries = 0;
  const std::pair<const char*, double*> numbers[] = {{"n_b", &s.n_b},
                                                     {"nodes", &nodes},
                                                     {"qp_iterations", &iterations},
                                                     {"face_binaries", &binaries},
                                                     {"time_to_first_s", &s.time_to_first_s},
                                                     {"time_to_optimal_s", &s.time_to_optimal_s},
                                                     {"time_s", &s.time_s},
                                                     {"cost", &s.cost},
                                                     {"bound", &s.bound},
                                                     {"gap", &s.gap}};
  for (const auto& [name, target] : numbers) fields.number(name, *target);
  s.nodes = static_cast<long>(nodes);
  s.qp_iterations = static_cast<long>(iterations);
  s.face_binaries = static_cast<long>(binaries);
  return s;
}

json clearance_json(const ClearanceReport& c) {
  json out = {{"shape", c.shape},     {"clearance", c.clearance}, {"lower_bound", c.lower_bound},
              {"t", c.time},          {"obstacle", c.obstacle},   {"collision", c.collision},
              {"samples", c.samples}, {"spacing", c.spacing}};
  if (c.collision) {
    out["collision_time"] = c.collision_time;
    out["collision_obstacle"] = c.collision_obstacle;
  }
  return out;
}

ClearanceReport read_clearance(Reader& reader, const json& value, const std::string& path) {
  ClearanceReport c;
  if (!reader.object(value, path,
                     {"shape", "clearance", "lower_bound", "t", "obstacle", "collision", "samples", "spacing",
                      "collision_time", "collision_obstacle"}))
    return c;
  Fields fields(reader, value, path);
  fields.string("shape", c.shape);
  fields.number("clearance", c.clearance);
  fields.number("lower_bound", c.lower_bound);
  fields.number("t", c.time);
  fields.string("obstacle", c.obstacle);
  fields.boolean("collision", c.collision);
  fields.integer("samples", c.samples);
  fields.number("spacing", c.spacing);
  if (c.collision) {
    fields.number("collision_time", c.collision_time);
    fields.string("collision_obstacle", c.collision_obstacle);
  }
  return c;
}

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
                     {"method", "time_penalty", "initial_durations", "durations", "minimum_durations",
                      "initial_cost", "cost", "initial_objective", "objective", "objective_history",
                      "iterations", "solves", "converged"}))
    return r;
  Fields fields(reader, value, path);
  std::string method;
  fields.string("method", method);
  if (const auto known = segment_time_method(method))
    r.method = *known;
  else if (!method.empty())
    reader.error(fields.at("method"), "unknown method \"" + method + "\"");
  const std::pair<const char*, double*> numbers[] = {{"time_penalty", &r.time_penalty},
                                                     {"initial_cost", &r.initial_cost},
                                                     {"cost", &r.cost},
                                                     {"initial_objective", &r.initial_objective},
                                                     {"objective", &r.objective}};
  for (const auto& [name, target] : numbers) fields.number(name, *target);
  const std::pair<const char*, std::vector<double>*> lists[] = {{"initial_durations", &r.initial_durations},
                                                                {"durations", &r.durations},
                                                                {"minimum_durations", &r.minimum_durations},
                                                                {"objective_history", &r.objective_history}};
  for (const auto& [name, target] : lists) {
    const json* list = fields.get(name);
    if (!list || !reader.array(*list, fields.at(name))) continue;
    for (size_t i = 0; i < list->size(); ++i)
      if (auto v = reader.number((*list)[i], index_path(fields.at(name), i))) target->push_back(*v);
  }
  fields.integer("iterations", r.iterations);
  fields.integer("solves", r.solves);
  fields.boolean("converged", r.converged);
  return r;
}

json feasibility_json(const FeasibilityReport& report) {
  json peaks = json::array();
  for (const Peak& peak : report.peaks) {
    json entry = {{"quantity", peak.quantity},
                  {"unit", peak.unit},
                  {"kind", peak.minimum ? "min" : "max"},
                  {"value", peak.value},
                  {"t", peak.time},
                  {"segment", peak.segment},
                  {"bound", peak.bound},
                  {"certified", peak.certified}};
    if (peak.limit) entry["limit"] = *peak.limit;
    if (peak.verdict) entry["verdict"] = to_string(*peak.verdict);
    peaks.push_back(entry);
  }
  json out = {{"verdict", to_string(report.verdict)},
              {"samples", report.samples},
              {"free_fall_samples", report.free_fall_samples},
              {"yaw_singular_samples", report.yaw_singular_samples},
              {"applied_time_scale", report.applied_time_scale},
              {"peaks", peaks}};
  if (report.minimum_time_scale) out["minimum_time_scale"] = *report.minimum_time_scale;
  return out;
}

constexpr const char* kSafetyOrders[] = {"velocity", "acceleration", "jerk", "snap"};

json safety_check_json(const SafetyCheck& check) {
  json peaks, times;
  for (int d = 0; d < 4; ++d) {
    peaks[kSafetyOrders[d]] = check.peaks[d];
    times[kSafetyOrders[d]] = check.times[d];
  }
  return {{"peaks", peaks}, {"times", times}, {"exceeded", check.exceeded}};
}

json safety_json(const SafetyReport& report) {
  json out = {{"planned", safety_check_json(report.planned)}, {"fallback_used", report.fallback_used}};
  if (report.fallback) out["fallback"] = safety_check_json(*report.fallback);
  return out;
}

FeasibilityReport read_feasibility(Reader& reader, const json& value, const std::string& path) {
  FeasibilityReport report;
  if (!reader.object(value, path,
                     {"verdict", "samples", "free_fall_samples", "yaw_singular_samples", "applied_time_scale",
                      "minimum_time_scale", "peaks"}))
    return report;
  Fields fields(reader, value, path);
  fields.verdict("verdict", report.verdict);
  fields.integer("samples", report.samples);
  fields.integer("free_fall_samples", report.free_fall_samples);
  fields.integer("yaw_singular_samples", report.yaw_singular_samples);
  fields.number("applied_time_scale", report.applied_time_scale);
  if (value.contains("minimum_time_scale"))
    fields.number("minimum_time_scale", report.minimum_time_scale.emplace());
  const json* peaks = fields.get("peaks");
  if (!peaks || !reader.array(*peaks, fields.at("peaks"))) return report;
  for (size_t i = 0; i < peaks->size(); ++i) {
    const std::string where = index_path(fields.at("peaks"), i);
    const json& entry = (*peaks)[i];
    if (!reader.object(
            entry, where,
            {"quantity", "unit", "kind", "value", "t", "segment", "bound", "certified", "limit", "verdict"}))
      continue;
    Fields peak_fields(reader, entry, where);
    Peak peak;
    peak_fields.string("quantity", peak.quantity);
    peak_fields.string("unit", peak.unit);
    std::string kind;
    peak_fields.string("kind", kind);
    if (kind != "max" && kind != "min" && !kind.empty())
      reader.error(peak_fields.at("kind"), "must be \"max\" or \"min\"");
    peak.minimum = kind == "min";
    peak_fields.number("value", peak.value);
    peak_fields.number("t", peak.time);
    peak_fields.integer("segment", peak.segment);
    peak_fields.number("bound", peak.bound);
    peak_fields.boolean("certified", peak.certified);
    if (entry.contains("limit")) peak_fields.number("limit", peak.limit.emplace());
    if (entry.contains("verdict")) peak_fields.verdict("verdict", peak.verdict.emplace());
    report.peaks.push_back(std::move(peak));
  }
  return report;
}

SafetyCheck read_safety_check(Reader& reader, const json& value, const std::string& path) {
  SafetyCheck check;
  if (!reader.object(value, path, {"peaks", "times", "exceeded"})) return check;
  Fields fields(reader, value, path);
  const std::pair<const char*, std::array<std::array<double, 3>, 4>*> tables[] = {{"peaks", &check.peaks},
                                                                                  {"times", &check.times}};
  for (const auto& [name, table] : tables) {
    const json* object = fields.get(name);
    if (!object || !reader.object(*object, fields.at(name), {"velocity", "acceleration", "jerk", "snap"}))
      continue;
    Fields orders(reader, *object, fields.at(name));
    for (int d = 0; d < 4; ++d) {
      const json* row = orders.get(kSafetyOrders[d]);
      if (!row) continue;
      if (!row->is_array() || row->size() != 3) {
        reader.error(orders.at(kSafetyOrders[d]), "must be an array of 3 numbers (x, y, z)");
        continue;
      }
      for (int a = 0; a < 3; ++a)
        if (auto n = reader.number((*row)[a], index_path(orders.at(kSafetyOrders[d]), a)))
          (*table)[d][a] = *n;
    }
  }
  if (const json* exceeded = fields.get("exceeded");
      exceeded && reader.array(*exceeded, fields.at("exceeded")))
    for (size_t i = 0; i < exceeded->size(); ++i)
      if (auto s = reader.string((*exceeded)[i], index_path(fields.at("exceeded"), i)))
        check.exceeded.push_back(*s);
  return check;
}

SafetyReport read_safety(Reader& reader, const json& value, const std::string& path) {
  SafetyReport report;
  if (!reader.object(value, path, {"planned", "fallback", "fallback_used"})) return report;
  Fields fields(reader, value, path);
  if (const json* planned = fields.get("planned"))
    report.planned = read_safety_check(reader, *planned, fields.at("planned"));
  if (value.contains("fallback"))
    report.fallback = read_safety_check(reader, value["fallback"], fields.at("fallback"));
  fields.boolean("fallback_used", report.fallback_used);
  return report;
}

}  // namespace

std::string write_plan_text(const Plan& plan, const PlanFileOptions& options) {
  json root;
  root["format"] = kPlanFormat;
  root["status"] = to_string(plan.status);
  root["message"] = plan.message;
  if (!plan.errors.empty()) {
    json errors = json::array();
    for (const ValidationError& error : plan.errors)
      errors.push_back({{"path", error.path}, {"reason", error.reason}});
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
    if (json parameters = json_fields::vehicle_parameters_json(vehicle.parameters); !parameters.empty())
      vehicles.back()["parameters"] = parameters;
    if (vehicle.obstacle_search)
      vehicles.back()["obstacle_search"] = obstacle_search_json(*vehicle.obstacle_search);
    if (vehicle.clearance) vehicles.back()["clearance"] = clearance_json(*vehicle.clearance);
    if (vehicle.feasibility) vehicles.back()["feasibility"] = feasibility_json(*vehicle.feasibility);
    if (vehicle.safety) vehicles.back()["safety"] = safety_json(*vehicle.safety);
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
  if (!reader.object(root, "",
                     {"format", "status", "message", "errors", "basis", "cost", "yaw_cost", "solve_time_s",
                      "statistics", "vehicles"}))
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
                           PlanStatus::kSolverFailed, PlanStatus::kInfeasible, PlanStatus::kUnsafe,
                           PlanStatus::kFeasible, PlanStatus::kTimeout, PlanStatus::kCollision})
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
  if (root.contains("statistics") &&
      reader.object(
          root["statistics"], "statistics",
          {"variables", "constraints", "factorizations", "refinement_steps", "kkt_residual", "inequalities",
           "active_constraints", "qp_iterations", "reused_solutions", "qp_solver"})) {
    SolveStatistics& s = plan.statistics;
    Fields fields(reader, root["statistics"], "statistics");
    const std::pair<const char*, int*> counts[] = {
        {"variables", &s.variables},           {"constraints", &s.constraints},
        {"factorizations", &s.factorizations}, {"refinement_steps", &s.refinement_steps},
        {"inequalities", &s.inequalities},     {"active_constraints", &s.active_constraints},
        {"qp_iterations", &s.qp_iterations},   {"reused_solutions", &s.reused_solutions}};
    for (const auto& [name, target] : counts) fields.integer(name, *target);
    fields.number("kkt_residual", s.kkt_residual);
    if (root["statistics"].contains("qp_solver")) fields.string("qp_solver", s.qp_solver);
  }
  const json* vehicles = required(root, "", "vehicles");
  if (reader.error_count() > 0 || !vehicles || !reader.array(*vehicles, "vehicles")) return result;
  for (size_t v = 0; v < vehicles->size(); ++v) {
    const std::string path = index_path("vehicles", v);
    const json& entry = (*vehicles)[v];
    if (!reader.object(
            entry, path,
            {"id", "model", "cost", "yaw_cost", "segments", "constraint_violation", "segment_times",
             "parameters", "feasibility", "safety", "obstacle_search", "clearance"}))
      continue;
    VehiclePlan vehicle;
    if (const json* id = required(entry, path, "id"))
      if (auto value = reader.string(*id, member_path(path, "id"))) vehicle.id = *value;
    if (entry.contains("model"))
      if (auto value = reader.string(entry["model"], member_path(path, "model"))) vehicle.model = *value;
    if (entry.contains("cost"))
      if (auto value = reader.number(entry["cost"], member_path(path, "cost"))) vehicle.cost = *value;
    if (entry.contains("yaw_cost"))
      if (auto value = reader.number(entry["yaw_cost"], member_path(path, "yaw_cost")))
        vehicle.yaw_cost = *value;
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
      vehicle.segment_times =
          read_segment_times(reader, entry["segment_times"], member_path(path, "segment_times"));
    if (entry.contains("parameters"))
      json_fields::read_vehicle_parameters(reader, entry["parameters"], member_path(path, "parameters"),
                                           vehicle.parameters);
    if (entry.contains("feasibility"))
      vehicle.feasibility = read_feasibility(reader, entry["feasibility"], member_path(path, "feasibility"));
    if (entry.contains("safety"))
      vehicle.safety = read_safety(reader, entry["safety"], member_path(path, "safety"));
    if (entry.contains("clearance"))
      vehicle.clearance = read_clearance(reader, entry["clearance"], member_path(path, "clearance"));
    if (entry.contains("obstacle_search"))
      vehicle.obstacle_search =
          read_obstacle_search(reader, entry["obstacle_search"], member_path(path, "obstacle_search"));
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
        if (w == 0)
          knots.push_back(start);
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
      vehicle.axes.emplace_back(
          LegendreBasis::get(plan.basis.coefficients, plan.basis.minimized_derivative(axis)), knots,
          std::move(coefficients[axis]));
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
