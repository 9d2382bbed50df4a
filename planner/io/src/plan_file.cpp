#include "snapplan/planner/io/plan_file.h"

#include "model_fields.h"

#include <cmath>
#include <concepts>
#include <limits>
#include <utility>

namespace snapplan::planner {

namespace field_table {

// The field tables of the plan file (docs/file-formats.md): every field of every report named
// once, for the writer and the reader alike (planner/io/src/field_table.h). `S` is the type
// or its const version (the writer walks const values). In field_table's namespace, where
// argument-dependent lookup finds them from the table's type (also for std::array fields).
template <class Table, Of<ObstacleSearch> S>
void describe(Table& t, S& s) {
  t.required("status", s.status);
  t.required("n_c", s.n_c);
  t.required("n_b", s.n_b);
  t.required("face_binaries", s.face_binaries);
  t.required("disjunctions", s.disjunctions);
  t.required("disjunctions_used", s.disjunctions_used);
  t.required("rounds", s.rounds);
  t.lenient("refined", s.refined);
  t.lenient("guarantee", s.guarantee);                  // plan files from before it: continuous, the default
  t.lenient("steps_per_segment", s.steps_per_segment);  // plan files from before it: 0, not said
  t.lenient("split_intervals", s.split_intervals);      // plan files from before them: 0
  t.lenient("split_rounds", s.split_rounds);
  t.required("nodes", s.nodes);
  t.required("qp_iterations", s.qp_iterations);
  t.required("incumbents", s.incumbents);
  t.required("time_to_first_s", s.time_to_first_s);
  t.required("time_to_optimal_s", s.time_to_optimal_s);
  t.required("time_s", s.time_s);
  t.required("cost", s.cost);
  t.required("bound", s.bound);
  t.required("gap", s.gap);
}

template <class Table, Of<ClearanceReport> C>
void describe(Table& t, C& c) {
  t.required("shape", c.shape);
  t.required("clearance", c.clearance);
  t.required("lower_bound", c.lower_bound);
  t.lenient("certified", c.certified);  // plan files from before it: 0, not shown clear by it
  t.required("t", c.time);
  t.required("obstacle", c.obstacle);
  t.required("collision", c.collision);
  t.required("samples", c.samples);
  t.required("spacing", c.spacing);
  t.required_if(c.collision, "collision_time", c.collision_time);
  t.required_if(c.collision, "collision_obstacle", c.collision_obstacle);
}

template <class Table, Of<Separation> S>
void describe(Table& t, S& s) {
  t.required("horizontal", s.horizontal);
  t.required("a_below_b", s.a_below_b);
  t.required("b_below_a", s.b_below_a);
}

template <class Table, Of<PairSeparation> P>
void describe(Table& t, P& p) {
  t.required("a", p.a);
  t.required("b", p.b);
  t.required("rule", p.rule);
  t.required("distance", p.distance);
  t.required("distance_t", p.distance_time);
  t.required("distance_bound", p.distance_bound);
  t.required("slack", p.slack);
  t.required("slack_t", p.slack_time);
  t.required("slack_bound", p.slack_bound);
  t.lenient("certified_slack", p.certified_slack);  // plan files from before it: 0
  t.required("collision", p.collision);
  t.required("samples", p.samples);
  t.required("spacing", p.spacing);
}

template <class Table, Of<TeamReport> R>
void describe(Table& t, R& r) {
  t.required("joint", r.joint);
  t.optional("search", r.search);
  t.required("n_b_obstacles", r.n_b_obstacles);
  t.required("n_b_vehicles", r.n_b_vehicles);
  t.required("pair_steps", r.pair_steps);
  t.required("refined_steps", r.refined_steps);
  t.required("weighted_cost", r.weighted_cost);
  t.required("pairs", r.pairs);
}

template <class Table, Of<InterceptReport> R>
void describe(Table& t, R& r) {
  t.required("time", r.time);
  t.required("cost", r.cost);
  t.required("position", r.position);
  t.required("velocity", r.velocity);
  t.required("evaluations", r.evaluations);
}

template <class Table, Of<SegmentTimeResult> R>
void describe(Table& t, R& r) {
  t.required("method", r.method);
  t.required("time_penalty", r.time_penalty);
  t.lenient("yaw_weight", r.yaw_weight);
  t.required("initial_durations", r.initial_durations);
  t.required("durations", r.durations);
  t.required("minimum_durations", r.minimum_durations);
  t.required("initial_cost", r.initial_cost);
  t.required("cost", r.cost);
  t.required("initial_objective", r.initial_objective);
  t.required("objective", r.objective);
  t.required("objective_history", r.objective_history);
  t.required("iterations", r.iterations);
  t.required("solves", r.solves);
  t.required("converged", r.converged);
}

template <class Table, Of<Peak> P>
void describe(Table& t, P& p) {
  t.required("quantity", p.quantity);
  t.required("unit", p.unit);
  t.choice("kind", p.minimum, "min", "max");  // a lower or an upper bound
  t.required("value", p.value);
  t.required("t", p.time);
  t.required("segment", p.segment);
  t.required("bound", p.bound);
  t.required("certified", p.certified);
  t.optional("limit", p.limit);
  t.optional("verdict", p.verdict);
}

template <class Table, Of<FeasibilityReport> R>
void describe(Table& t, R& r) {
  t.required("verdict", r.verdict);
  t.required("samples", r.samples);
  t.required("free_fall_samples", r.free_fall_samples);
  t.required("yaw_singular_samples", r.yaw_singular_samples);
  t.required("applied_time_scale", r.applied_time_scale);
  t.optional("minimum_time_scale", r.minimum_time_scale);
  t.required("peaks", r.peaks);
}

// Per-axis peaks of derivatives 1..4, keyed by the derivative's name.
template <class Table, class Orders>
requires Of < Orders, std::array < std::array<double, 3>,
4 >> void describe(Table& t, Orders& orders) {
  for (int d = 1; d <= 4; ++d) t.required(derivative_name(d), orders[d - 1]);
}

template <class Table, Of<SafetyCheck> C>
void describe(Table& t, C& c) {
  t.required("peaks", c.peaks);
  t.required("times", c.times);
  t.required("exceeded", c.exceeded);
}

template <class Table, Of<SafetyReport> R>
void describe(Table& t, R& r) {
  t.required("planned", r.planned);
  t.optional("fallback", r.fallback);
  t.required("fallback_used", r.fallback_used);
}

template <class Table, Of<SolveStatistics> S>
void describe(Table& t, S& s) {
  t.required("variables", s.variables);
  t.required("constraints", s.constraints);
  t.required("factorizations", s.factorizations);
  t.required("refinement_steps", s.refinement_steps);
  t.required("kkt_residual", s.kkt_residual);
  t.required("inequalities", s.inequalities);
  t.required("active_constraints", s.active_constraints);
  t.required("qp_iterations", s.qp_iterations);
  t.required("reused_solutions", s.reused_solutions);
  t.written_if(s.qp_solver != QpSolverKind::kNone, "qp_solver", s.qp_solver);
}

template <class Table, Of<ConstraintViolations> V>
void describe(Table& t, V& v) {
  t.optional("corridor", v.corridor);
  t.optional("polytope", v.polytope);
  t.optional("derivative_bound", v.derivative_bound);
  t.optional("motion_limit", v.motion_limit);
}

template <class Table, Of<ContinuousGuarantee> C>
void describe(Table& t, C& c) {
  t.required("rounds", c.rounds);
  t.required("intervals", c.intervals);
  t.required("certified_excess", c.certified_excess);
}

template <class Table, Of<ValidationError> E>
void describe(Table& t, E& e) {
  t.required("path", e.path);
  t.required("reason", e.reason);
}

}  // namespace field_table

namespace {

using field_table::Of;
using json_fields::index_path;
using json_fields::json;
using json_fields::member_path;
using json_fields::Reader;

json vector_json(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

bool any(const ConstraintViolations& v) {
  return v.corridor || v.polytope || v.derivative_bound || v.motion_limit;
}

// The vehicle's fields besides its segments and parameters, which have their own shapes.
template <class Table, Of<VehiclePlan> V>
void describe_vehicle(Table& t, V& v) {
  t.required("id", v.id);
  t.lenient("model", v.model);
  t.lenient("cost", v.cost);
  t.lenient("yaw_cost", v.yaw_cost);
  t.written_if(any(v.constraint_violation), "constraint_violation", v.constraint_violation);
  t.optional("continuous", v.continuous);
  t.optional("segment_times", v.segment_times);
  t.optional("intercept", v.intercept);
  t.optional("obstacle_search", v.obstacle_search);
  t.optional("clearance", v.clearance);
  t.optional("feasibility", v.feasibility);
  t.optional("safety", v.safety);
}

template <class Table, Of<Plan> P>
void describe_plan(Table& t, P& p) {
  t.required("status", p.status);
  t.lenient("message", p.message);
  t.written_if(!p.errors.empty(), "errors", p.errors);
  t.written_if(!p.warnings.empty(), "warnings", p.warnings);
  t.required("basis", p.basis);
  t.lenient("cost", p.cost);
  t.lenient("yaw_cost", p.yaw_cost);
  t.lenient("solve_time_s", p.solve_time_s);
  t.lenient("statistics", p.statistics);
  t.optional("team", p.team);
}

json segments_json(const VehiclePlan& vehicle, const PlanFileOptions& options) {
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
  return segments;
}

// The segments into the vehicle's axes; false (with errors) when they do not describe a
// piecewise polynomial of the basis.
bool read_segments(Reader& reader, const json& segments, const std::string& path, const Basis& basis,
                   VehiclePlan& vehicle) {
  if (!reader.array(segments, path)) return false;
  if (segments.empty()) {
    reader.error(path, "needs at least one segment");
    return false;
  }
  const size_t errors_before = reader.error_count();
  std::vector<double> knots;
  std::vector<std::vector<Eigen::VectorXd>> coefficients(kAxisCount);
  for (size_t w = 0; w < segments.size(); ++w) {
    const std::string spath = index_path(path, w);
    const json& segment = segments[w];
    if (!reader.object(segment, spath, {"t0", "t1", "x", "y", "z", "yaw", "monomial"})) continue;
    field_table::FieldReader fields(reader, segment, spath);
    double start = std::numeric_limits<double>::quiet_NaN(), end = start;
    fields.required("t0", start);
    fields.required("t1", end);
    if (std::isfinite(start) && std::isfinite(end)) {
      if (w == 0)
        knots.push_back(start);
      else if (!knots.empty() && start != knots.back())
        reader.error(member_path(spath, "t0"), "must equal the previous segment's t1");
      if (!(end > start)) reader.error(member_path(spath, "t1"), "must be greater than t0");
      knots.push_back(end);
    }
    for (int axis = 0; axis < kAxisCount; ++axis) {
      std::vector<double> values;
      const std::string apath = member_path(spath, axis_name(axis));
      const size_t before = reader.error_count();
      fields.required(axis_name(axis), values);
      if (reader.error_count() != before) continue;
      if (static_cast<int>(values.size()) != basis.coefficients) {
        reader.error(apath, "must hold basis.coefficients = " + std::to_string(basis.coefficients) +
                                " numbers, got " + std::to_string(values.size()));
        continue;
      }
      coefficients[axis].push_back(Eigen::Map<const Eigen::VectorXd>(values.data(), basis.coefficients));
    }
  }
  if (reader.error_count() != errors_before) return false;
  for (int axis = 0; axis < kAxisCount; ++axis)
    vehicle.axes.emplace_back(LegendreBasis::get(basis.coefficients, basis.minimized_derivative(axis)), knots,
                              std::move(coefficients[axis]));
  return true;
}

std::vector<std::string_view> keys_with(std::vector<std::string_view> keys,
                                        std::initializer_list<std::string_view> more) {
  keys.insert(keys.end(), more.begin(), more.end());
  return keys;
}

}  // namespace

std::string write_plan_text(const Plan& plan, const PlanFileOptions& options) {
  json root;
  root["format"] = kPlanFormat;
  field_table::Writer writer(root);
  describe_plan(writer, plan);
  json vehicles = json::array();
  for (const VehiclePlan& vehicle : plan.vehicles) {
    json entry;
    field_table::Writer fields(entry);
    describe_vehicle(fields, vehicle);
    entry["segments"] = segments_json(vehicle, options);
    if (json parameters = json_fields::vehicle_parameters_json(vehicle.parameters); !parameters.empty())
      entry["parameters"] = parameters;
    vehicles.push_back(std::move(entry));  // moves: a plan of 10⁵ segments is ~10⁶ values
  }
  root["vehicles"] = std::move(vehicles);
  std::string text = root.dump(2);
  text += '\n';
  return text;
}

PlanReadResult read_plan_text(std::string_view text) {
  PlanReadResult result;
  const auto document = json_fields::parse_strict(text, result.errors);
  if (!document) return result;
  Reader reader(result.errors);
  const json& root = *document;
  const Plan plan_keys_of;
  const VehiclePlan vehicle_keys_of;
  field_table::KeyList root_keys;
  describe_plan(root_keys, std::as_const(plan_keys_of));
  if (root.is_object() && root.contains("format") && root["format"] == kProblemFormat) {
    reader.error("format", std::string("this is a problem file (") + std::string(kProblemFormat) +
                               "), not a plan: plan it first (snapplan plan)");
    return result;
  }
  if (!reader.object(root, "", keys_with(root_keys.names, {"format", "vehicles"}))) return result;
  Plan plan;
  field_table::FieldReader fields(reader, root, "");
  std::string format;
  fields.required("format", format);
  if (!format.empty() && format != kPlanFormat)
    reader.error("format", "unknown format \"" + format + "\" (this version reads \"" +
                               std::string(kPlanFormat) + "\")");
  describe_plan(fields, plan);
  if (root.contains("basis") && reader.error_count() == 0)
    for (int axis = 0; axis < kAxisCount; ++axis) {
      const int k = plan.basis.minimized_derivative(axis);
      if (k < 1 || plan.basis.coefficients <= k || plan.basis.coefficients > kMaxCoefficients) {
        reader.error("basis", "coefficients and minimised derivatives do not describe a valid basis");
        break;
      }
    }
  if (!root.contains("vehicles")) reader.error("vehicles", "required field is missing");
  if (reader.error_count() > 0 || !reader.array(root["vehicles"], "vehicles")) return result;
  field_table::KeyList vehicle_keys;
  describe_vehicle(vehicle_keys, std::as_const(vehicle_keys_of));
  const std::vector<std::string_view> known = keys_with(vehicle_keys.names, {"segments", "parameters"});
  for (size_t v = 0; v < root["vehicles"].size(); ++v) {
    const std::string path = index_path("vehicles", v);
    const json& entry = root["vehicles"][v];
    if (!reader.object(entry, path, known)) continue;
    VehiclePlan vehicle;
    field_table::FieldReader vehicle_fields(reader, entry, path);
    describe_vehicle(vehicle_fields, vehicle);
    if (entry.contains("parameters"))
      json_fields::read_vehicle_parameters(reader, entry["parameters"], member_path(path, "parameters"),
                                           vehicle.parameters);
    if (!entry.contains("segments")) {
      reader.error(member_path(path, "segments"), "required field is missing");
      continue;
    }
    if (read_segments(reader, entry["segments"], member_path(path, "segments"), plan.basis, vehicle))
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
