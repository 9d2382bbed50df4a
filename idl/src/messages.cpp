#include "snapplan/idl/messages.h"

#include "snapplan/planner/model/validation.h"

#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace snapplan::idl {

namespace {

using planner::ValidationError;

char* copy_string(const std::string& text) { return dds_string_dup(text.c_str()); }
std::string text_of(const char* text) { return text ? std::string(text) : std::string(); }

// A sequence of `count` zeroed elements, owned by the sample (_release).
template <class Sequence>
void allocate(Sequence& sequence, size_t count) {
  using Element = std::remove_pointer_t<decltype(sequence._buffer)>;
  sequence._maximum = sequence._length = static_cast<uint32_t>(count);
  sequence._buffer = count ? static_cast<Element*>(dds_alloc(sizeof(Element) * count)) : nullptr;
  if (count) std::memset(sequence._buffer, 0, sizeof(Element) * count);
  sequence._release = true;
}

snapplan_msg_OptionalNumber number(const std::optional<double>& value) {
  return {.set = value.has_value(), .number = value.value_or(0.0)};
}
std::optional<double> number(const snapplan_msg_OptionalNumber& value) {
  return value.set ? std::optional<double>(value.number) : std::nullopt;
}

std::string at(const std::string& path, size_t index) { return path + "[" + std::to_string(index) + "]"; }

// Rows of 3 numbers and their right-hand sides, as sequences.
void fill_half_spaces(const std::vector<std::array<double, 3>>& normals, const std::vector<double>& offsets,
                      dds_sequence_double& a, dds_sequence_double& b) {
  allocate(a, 3 * normals.size());
  allocate(b, offsets.size());
  for (size_t r = 0; r < normals.size(); ++r)
    for (int c = 0; c < 3; ++c) a._buffer[3 * r + c] = normals[r][c];
  for (size_t r = 0; r < offsets.size(); ++r) b._buffer[r] = offsets[r];
}

bool read_half_spaces(const dds_sequence_double& a, const dds_sequence_double& b, const std::string& path,
                      std::vector<std::array<double, 3>>& normals, std::vector<double>& offsets,
                      std::vector<ValidationError>& errors) {
  if (a._length != 3 * b._length) {
    errors.push_back({path, "needs 3 numbers of A per number of b, got " + std::to_string(a._length) +
                                " and " + std::to_string(b._length)});
    return false;
  }
  for (uint32_t r = 0; r < b._length; ++r) {
    normals.push_back({a._buffer[3 * r], a._buffer[3 * r + 1], a._buffer[3 * r + 2]});
    offsets.push_back(b._buffer[r]);
  }
  return true;
}

// Every struct below is written with designated initialisers, member by member in both
// directions, so that a swapped or forgotten member does not compile (the compiler checks
// names and order) — tests/idl/test_messages.cpp sets every field to a non-default value.
snapplan_msg_Basis basis_message(const planner::Basis& b) {
  return {.coefficients = b.coefficients,
          .minimize_derivative = b.minimize_derivative,
          .yaw_minimize_derivative = b.yaw_minimize_derivative};
}
planner::Basis basis_of(const snapplan_msg_Basis& b) {
  return {.coefficients = b.coefficients,
          .minimize_derivative = b.minimize_derivative,
          .yaw_minimize_derivative = b.yaw_minimize_derivative};
}

snapplan_msg_Collision collision_message(const planner::CollisionOptions& c) {
  return {.steps_per_segment = c.steps_per_segment,
          .overlap = c.overlap,
          .margin = c.margin,
          .time_limit_s = c.time_limit_s,
          .node_limit = c.node_limit,
          .relative_gap = c.relative_gap,
          .cylinder = c.shape == geometry::VehicleShape::kCylinder,
          .check_resolution = c.check_resolution,
          .refine_points = c.refine_points,
          .per_interval = c.per_interval};
}
planner::CollisionOptions collision_of(const snapplan_msg_Collision& c) {
  return {.steps_per_segment = c.steps_per_segment,
          .overlap = c.overlap,
          .refine_points = c.refine_points,
          .per_interval = c.per_interval,
          .margin = c.margin,
          .shape = c.cylinder ? geometry::VehicleShape::kCylinder : geometry::VehicleShape::kBox,
          .check_resolution = c.check_resolution,
          .time_limit_s = c.time_limit_s,
          .node_limit = static_cast<long>(c.node_limit),
          .relative_gap = c.relative_gap};
}

snapplan_msg_Safety safety_message(const planner::SafetyThresholds& s) {
  return {.velocity = number(s.velocity),
          .acceleration = number(s.acceleration),
          .jerk = number(s.jerk),
          .snap = number(s.snap)};
}
planner::SafetyThresholds safety_of(const snapplan_msg_Safety& s) {
  return {.velocity = number(s.velocity),
          .acceleration = number(s.acceleration),
          .jerk = number(s.jerk),
          .snap = number(s.snap)};
}

// Guarantee travels as its enum value (0 continuous, 1 samples); anything else is an error
// at `path`, and the default stands.
planner::Guarantee guarantee_of(int32_t value, const std::string& path,
                                std::vector<ValidationError>& errors) {
  if (value == static_cast<int32_t>(planner::Guarantee::kSamples)) return planner::Guarantee::kSamples;
  if (value != static_cast<int32_t>(planner::Guarantee::kContinuous))
    errors.push_back(
        {path + ".guarantee", "must be 0 (continuous) or 1 (samples), got " + std::to_string(value)});
  return planner::Guarantee::kContinuous;
}

snapplan_msg_Corridor corridor_message(const planner::Corridor& c) {
  return {.segment = c.segment,
          .half_width = c.half_width,
          .samples = c.samples,
          .guarantee = static_cast<int32_t>(c.guarantee)};
}
planner::Corridor corridor_of(const snapplan_msg_Corridor& c, const std::string& path,
                              std::vector<ValidationError>& errors) {
  return {.segment = c.segment,
          .half_width = c.half_width,
          .samples = c.samples,
          .guarantee = guarantee_of(c.guarantee, path, errors)};
}

// The optional scalar vehicle parameters, member for member.
using ParameterPair = std::pair<std::optional<double> planner::VehicleParameters::*,
                                snapplan_msg_OptionalNumber snapplan_msg_VehicleParameters::*>;
constexpr std::array<ParameterPair, 10> kParameters = {{
    {&planner::VehicleParameters::mass, &snapplan_msg_VehicleParameters::mass},
    {&planner::VehicleParameters::arm_length, &snapplan_msg_VehicleParameters::arm_length},
    {&planner::VehicleParameters::thrust_coefficient, &snapplan_msg_VehicleParameters::thrust_coefficient},
    {&planner::VehicleParameters::moment_coefficient, &snapplan_msg_VehicleParameters::moment_coefficient},
    {&planner::VehicleParameters::motor_gain, &snapplan_msg_VehicleParameters::motor_gain},
    {&planner::VehicleParameters::min_rotor_speed, &snapplan_msg_VehicleParameters::min_rotor_speed},
    {&planner::VehicleParameters::max_rotor_speed, &snapplan_msg_VehicleParameters::max_rotor_speed},
    {&planner::VehicleParameters::max_tilt, &snapplan_msg_VehicleParameters::max_tilt},
    {&planner::VehicleParameters::max_body_rate_xy, &snapplan_msg_VehicleParameters::max_body_rate_xy},
    {&planner::VehicleParameters::max_yaw_rate, &snapplan_msg_VehicleParameters::max_yaw_rate},
}};

}  // namespace

namespace {

void fill_team(const planner::TeamOptions& team, snapplan_msg_Team& to) {
  to.given = true;
  to.joint = team.joint;
  to.downwash = team.downwash;
  to.max_pair_steps = team.max_pair_steps;
  allocate(to.separations, team.separations.size());
  for (size_t r = 0; r < team.separations.size(); ++r) {
    const planner::SeparationRule& rule = team.separations[r];
    // A rule must name two vehicles (validated): an empty id stands for a missing one.
    to.separations._buffer[r] = {.a = copy_string(rule.vehicles.size() > 0 ? rule.vehicles[0] : ""),
                                 .b = copy_string(rule.vehicles.size() > 1 ? rule.vehicles[1] : ""),
                                 .horizontal = number(rule.horizontal),
                                 .a_below_b = number(rule.a_below_b),
                                 .b_below_a = number(rule.b_below_a)};
  }
}

}  // namespace

namespace {

void fill_keyframe(const planner::Keyframe& keyframe, snapplan_msg_Keyframe& to) {
  to.t = keyframe.time;
  to.t_fixed = keyframe.time_fixed;
  to.yaw_hold = keyframe.yaw_hold;
  if (const auto& attitude = keyframe.attitude)
    to.attitude = {
        .set = true, .roll = attitude->roll, .pitch = attitude->pitch, .thrust = number(attitude->thrust)};
  for (int axis = 0; axis < planner::kAxisCount; ++axis)
    for (int order = 0; order <= planner::kMaxFixedOrder; ++order)
      to.conditions[axis * 5 + order] = number(keyframe.fixed[axis][order]);
}

// A vehicle's limits, allocation flag and intercept.
void fill_limits(const planner::Vehicle& vehicle, snapplan_msg_Vehicle& out) {
  const planner::MotionLimits& l = vehicle.limits;
  out.limits = {.speed = number(l.speed),
                .acceleration = number(l.acceleration),
                .jerk = number(l.jerk),
                .thrust = l.thrust,
                .tilt = l.tilt,
                .samples = l.samples,
                .guarantee = static_cast<int32_t>(l.guarantee)};
  out.allocate_times = vehicle.allocate_times;
  if (const auto& i = vehicle.intercept) {
    out.intercept.set = true;
    std::copy(i->target.position.begin(), i->target.position.end(), out.intercept.position);
    std::copy(i->target.velocity.begin(), i->target.velocity.end(), out.intercept.velocity);
    out.intercept.t = i->target.time;
    out.intercept.motion = static_cast<int32_t>(i->target.motion);
    out.intercept.window_start = i->window_start;
    out.intercept.window_end = i->window_end;
    out.intercept.match_velocity = i->match_velocity;
    out.intercept.samples = i->samples;
    out.intercept.time_penalty = i->time_penalty;
  }
}

// Their inverse; an unknown motion or guarantee is named.
void read_limits(const snapplan_msg_Vehicle& in, const std::string& path, planner::Vehicle& vehicle,
                 std::vector<ValidationError>& errors) {
  const snapplan_msg_MotionLimits& l = in.limits;
  vehicle.limits = {.speed = number(l.speed),
                    .acceleration = number(l.acceleration),
                    .jerk = number(l.jerk),
                    .thrust = l.thrust,
                    .tilt = l.tilt,
                    .samples = l.samples == 0 ? planner::kDefaultSamples : l.samples,
                    .guarantee = guarantee_of(l.guarantee, path + ".limits", errors)};
  vehicle.allocate_times = in.allocate_times;
  if (!in.intercept.set) return;
  const snapplan_msg_Intercept& i = in.intercept;
  planner::Intercept intercept;
  std::copy(i.position, i.position + 3, intercept.target.position.begin());
  std::copy(i.velocity, i.velocity + 3, intercept.target.velocity.begin());
  intercept.target.time = i.t;
  if (i.motion == 1)
    intercept.target.motion = planner::TargetMotion::kConstantVelocity;
  else if (i.motion != 0)
    errors.push_back(
        {path + ".intercept.target.motion", "unknown target motion " + std::to_string(i.motion)});
  intercept.window_start = i.window_start;
  intercept.window_end = i.window_end;
  intercept.match_velocity = i.match_velocity;
  intercept.samples = i.samples;
  intercept.time_penalty = i.time_penalty;
  vehicle.intercept = intercept;
}

}  // namespace

void fill_request(const planner::Problem& problem, snapplan_msg_PlanRequest& request) {
  request.basis = basis_message(problem.basis);
  request.time = {.optimize = problem.time.optimize,
                  .total = number(problem.time.total),
                  .time_penalty = problem.time.time_penalty,
                  .method = static_cast<int32_t>(problem.time.method),
                  .fastest = problem.time.fastest,
                  .yaw_weight = number(problem.time.yaw_weight)};
  allocate(request.vehicles, problem.vehicles.size());
  for (size_t v = 0; v < problem.vehicles.size(); ++v) {
    const planner::Vehicle& vehicle = problem.vehicles[v];
    snapplan_msg_Vehicle& out = request.vehicles._buffer[v];
    out.id = copy_string(vehicle.id);
    out.model = copy_string(vehicle.model);
    out.weight = vehicle.weight;
    const planner::VehicleParameters& p = vehicle.parameters;
    for (const auto& [ours, theirs] : kParameters) out.parameters.*theirs = number(p.*ours);
    out.parameters.inertia_set = p.inertia.has_value();
    out.parameters.collision_box_set = p.collision_box.has_value();
    if (p.inertia) std::copy(p.inertia->begin(), p.inertia->end(), out.parameters.inertia);
    if (p.collision_box)
      std::copy(p.collision_box->begin(), p.collision_box->end(), out.parameters.collision_box);
    out.safety = safety_message(vehicle.safety);
    fill_limits(vehicle, out);
    allocate(out.keyframes, vehicle.keyframes.size());
    for (size_t k = 0; k < vehicle.keyframes.size(); ++k)
      fill_keyframe(vehicle.keyframes[k], out.keyframes._buffer[k]);
    allocate(out.corridors, vehicle.corridors.size());
    for (size_t c = 0; c < vehicle.corridors.size(); ++c)
      out.corridors._buffer[c] = corridor_message(vehicle.corridors[c]);
    allocate(out.polytopes, vehicle.polytopes.size());
    for (size_t q = 0; q < vehicle.polytopes.size(); ++q) {
      const planner::PolytopeCorridor& polytope = vehicle.polytopes[q];
      snapplan_msg_Polytope& to = out.polytopes._buffer[q];
      to.segment = polytope.segment;
      to.samples = polytope.samples;
      to.guarantee = static_cast<int32_t>(polytope.guarantee);
      fill_half_spaces(polytope.normals, polytope.offsets, to.normals, to.offsets);
    }
    allocate(out.bounds, vehicle.bounds.size());
    for (size_t b = 0; b < vehicle.bounds.size(); ++b) {
      const planner::DerivativeBound& bound = vehicle.bounds[b];
      snapplan_msg_DerivativeBound& to = out.bounds._buffer[b];
      to.derivative = bound.derivative;
      to.samples = bound.samples;
      to.guarantee = static_cast<int32_t>(bound.guarantee);
      for (int a = 0; a < 3; ++a) to.min[a] = number(bound.min[a]), to.max[a] = number(bound.max[a]);
      allocate(to.segments, bound.segments.size());
      for (size_t s = 0; s < bound.segments.size(); ++s) to.segments._buffer[s] = bound.segments[s];
    }
  }
  allocate(request.obstacles, problem.obstacles.size());
  for (size_t o = 0; o < problem.obstacles.size(); ++o) {
    const planner::Obstacle& obstacle = problem.obstacles[o];
    snapplan_msg_Obstacle& to = request.obstacles._buffer[o];
    to.id = copy_string(obstacle.id);
    std::vector<std::array<double, 3>> normals;
    std::vector<double> offsets;
    for (int f = 0; f < obstacle.shape.faces(); ++f) {
      normals.push_back(
          {obstacle.shape.normals(f, 0), obstacle.shape.normals(f, 1), obstacle.shape.normals(f, 2)});
      offsets.push_back(obstacle.shape.offsets[f]);
    }
    fill_half_spaces(normals, offsets, to.normals, to.offsets);
    std::copy(obstacle.velocity.begin(), obstacle.velocity.end(), to.velocity);
    allocate(to.path, obstacle.path.size());
    for (size_t i = 0; i < obstacle.path.size(); ++i) {
      to.path._buffer[i].t = obstacle.path[i].first;
      std::copy(obstacle.path[i].second.begin(), obstacle.path[i].second.end(), to.path._buffer[i].offset);
    }
  }
  request.collision = collision_message(problem.collision);
  fill_team(problem.team, request.team);
  request.yaw_wrap_off = !problem.yaw_wrap;
  request.collision_guarantee = problem.collision.guarantee == planner::Guarantee::kSamples ? 2 : 1;
}

namespace {

// One vehicle of a request; errors with the file's paths under `path`.
planner::Vehicle read_vehicle(const snapplan_msg_Vehicle& in, const std::string& path,
                              std::vector<ValidationError>& errors) {
  planner::Vehicle vehicle;
  vehicle.id = text_of(in.id);
  vehicle.model = text_of(in.model);
  if (in.weight != 0.0) vehicle.weight = in.weight;
  const snapplan_msg_VehicleParameters& p = in.parameters;
  planner::VehicleParameters& to = vehicle.parameters;
  for (const auto& [ours, theirs] : kParameters) to.*ours = number(p.*theirs);
  if (p.inertia_set) to.inertia.emplace(), std::copy(p.inertia, p.inertia + 9, to.inertia->begin());
  if (p.collision_box_set)
    to.collision_box.emplace(), std::copy(p.collision_box, p.collision_box + 3, to.collision_box->begin());
  vehicle.safety = safety_of(in.safety);
  read_limits(in, path, vehicle, errors);
  for (uint32_t k = 0; k < in.keyframes._length; ++k) {
    const snapplan_msg_Keyframe& from = in.keyframes._buffer[k];
    planner::Keyframe keyframe;
    keyframe.time = from.t;
    keyframe.time_fixed = from.t_fixed;
    keyframe.yaw_hold = from.yaw_hold;
    if (from.attitude.set)
      keyframe.attitude =
          planner::Attitude{from.attitude.roll, from.attitude.pitch, number(from.attitude.thrust)};
    for (int axis = 0; axis < planner::kAxisCount; ++axis)
      for (int order = 0; order <= planner::kMaxFixedOrder; ++order)
        keyframe.fixed[axis][order] = number(from.conditions[axis * 5 + order]);
    vehicle.keyframes.push_back(keyframe);
  }
  for (uint32_t c = 0; c < in.corridors._length; ++c)
    vehicle.corridors.push_back(corridor_of(in.corridors._buffer[c], at(path + ".corridors", c), errors));
  for (uint32_t q = 0; q < in.polytopes._length; ++q) {
    const snapplan_msg_Polytope& from = in.polytopes._buffer[q];
    planner::PolytopeCorridor polytope;
    polytope.segment = from.segment;
    polytope.samples = from.samples;
    polytope.guarantee = guarantee_of(from.guarantee, at(path + ".polytopes", q), errors);
    if (read_half_spaces(from.normals, from.offsets, at(path + ".polytopes", q), polytope.normals,
                         polytope.offsets, errors))
      vehicle.polytopes.push_back(std::move(polytope));
  }
  for (uint32_t b = 0; b < in.bounds._length; ++b) {
    const snapplan_msg_DerivativeBound& from = in.bounds._buffer[b];
    planner::DerivativeBound bound;
    bound.derivative = from.derivative;
    bound.samples = from.samples;
    bound.guarantee = guarantee_of(from.guarantee, at(path + ".bounds", b), errors);
    for (int a = 0; a < 3; ++a) bound.min[a] = number(from.min[a]), bound.max[a] = number(from.max[a]);
    bound.segments.assign(from.segments._buffer, from.segments._buffer + from.segments._length);
    vehicle.bounds.push_back(std::move(bound));
  }
  return vehicle;
}

// One obstacle of a request; nullopt (with an error) when its half-spaces are malformed.
std::optional<planner::Obstacle> read_obstacle(const snapplan_msg_Obstacle& from, const std::string& path,
                                               std::vector<ValidationError>& errors) {
  planner::Obstacle obstacle;
  obstacle.id = text_of(from.id);
  std::vector<std::array<double, 3>> normals;
  std::vector<double> offsets;
  if (!read_half_spaces(from.normals, from.offsets, path + ".polytope", normals, offsets, errors))
    return std::nullopt;
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(static_cast<Eigen::Index>(normals.size()), 3);
  for (size_t r = 0; r < normals.size(); ++r)
    a.row(static_cast<Eigen::Index>(r)) = Eigen::RowVector3d(normals[r].data());
  try {
    obstacle.shape = geometry::ConvexPolytope::from_half_spaces(
        a, Eigen::Map<const Eigen::VectorXd>(offsets.data(), static_cast<Eigen::Index>(offsets.size())));
  } catch (const std::invalid_argument& e) {
    errors.push_back({path + ".polytope", e.what()});
    return std::nullopt;
  }
  std::copy(from.velocity, from.velocity + 3, obstacle.velocity.begin());
  for (uint32_t i = 0; i < from.path._length; ++i) {
    std::array<double, 3> offset{};
    std::copy(from.path._buffer[i].offset, from.path._buffer[i].offset + 3, offset.begin());
    obstacle.path.emplace_back(from.path._buffer[i].t, offset);
  }
  return obstacle;
}

}  // namespace

RequestReadResult read_request(const snapplan_msg_PlanRequest& request) {
  RequestReadResult result;
  std::vector<ValidationError>& errors = result.errors;
  planner::Problem problem;
  problem.basis = basis_of(request.basis);
  problem.time.optimize = request.time.optimize;
  problem.time.total = number(request.time.total);
  problem.time.time_penalty = request.time.time_penalty;
  problem.time.fastest = request.time.fastest;
  problem.time.yaw_weight = number(request.time.yaw_weight).value_or(1.0);
  if (request.time.method < 0 ||
      request.time.method > static_cast<int32_t>(planner::SegmentTimeMethod::kNlopt))
    errors.push_back({"time.method", "unknown value " + std::to_string(request.time.method) +
                                         " (this server knows 0 to 3: a newer client?)"});
  else
    problem.time.method = static_cast<planner::SegmentTimeMethod>(request.time.method);
  for (uint32_t v = 0; v < request.vehicles._length; ++v)
    problem.vehicles.push_back(read_vehicle(request.vehicles._buffer[v], at("vehicles", v), errors));
  for (uint32_t o = 0; o < request.obstacles._length; ++o)
    if (auto obstacle = read_obstacle(request.obstacles._buffer[o], at("obstacles", o), errors))
      problem.obstacles.push_back(std::move(*obstacle));
  problem.collision = collision_of(request.collision);
  // In the request's top level, not in the @final Collision, so that an older client's request
  // still reads; it did not say, and a face per step was then the thesis's sampled method.
  if (request.collision_guarantee == 0)
    problem.collision.guarantee =
        request.collision.per_interval ? planner::Guarantee::kContinuous : planner::Guarantee::kSamples;
  else if (request.collision_guarantee == 1 || request.collision_guarantee == 2)
    problem.collision.guarantee =
        request.collision_guarantee == 2 ? planner::Guarantee::kSamples : planner::Guarantee::kContinuous;
  else
    errors.push_back({"collision.guarantee", "must be 1 (continuous) or 2 (samples), got " +
                                                 std::to_string(request.collision_guarantee)});
  problem.yaw_wrap = !request.yaw_wrap_off;
  if (const snapplan_msg_Team& team = request.team; team.given) {
    problem.team.joint = team.joint;
    problem.team.downwash = team.downwash;
    problem.team.max_pair_steps = static_cast<long>(team.max_pair_steps);
    for (uint32_t r = 0; r < team.separations._length; ++r) {
      const snapplan_msg_SeparationRule& rule = team.separations._buffer[r];
      problem.team.separations.push_back({{text_of(rule.a), text_of(rule.b)},
                                          number(rule.horizontal),
                                          number(rule.a_below_b),
                                          number(rule.b_below_a)});
    }
  }
  if (errors.empty()) errors = planner::validate(problem);
  if (errors.empty()) result.problem = std::move(problem);
  return result;
}

void fill_reply(const planner::Plan& plan, snapplan_msg_PlanReply& reply) {
  reply.status = static_cast<int32_t>(plan.status);
  reply.message = copy_string(plan.message);
  allocate(reply.reasons, plan.errors.size());
  for (size_t e = 0; e < plan.errors.size(); ++e)
    reply.reasons._buffer[e] = {.path = copy_string(plan.errors[e].path),
                                .reason = copy_string(plan.errors[e].reason)};
  reply.cost = plan.cost;
  reply.solve_time_s = plan.solve_time_s;
  reply.basis = basis_message(plan.basis);
  reply.plan_file = copy_string("");
  allocate(reply.vehicles, plan.vehicles.size());
  for (size_t v = 0; v < plan.vehicles.size(); ++v) {
    const planner::VehiclePlan& vehicle = plan.vehicles[v];
    snapplan_msg_VehicleResult& to = reply.vehicles._buffer[v];
    to.id = copy_string(vehicle.id);
    to.model = copy_string(vehicle.model);
    const planner::PiecewisePolynomial& x = vehicle.axis(planner::Axis::kX);
    allocate(to.knots, x.knots().size());
    std::copy(x.knots().begin(), x.knots().end(), to.knots._buffer);
    const int n = plan.basis.coefficients;
    allocate(to.coefficients, static_cast<size_t>(x.segment_count()) * planner::kAxisCount * n);
    for (int w = 0; w < x.segment_count(); ++w)
      for (int axis = 0; axis < planner::kAxisCount; ++axis)
        for (int i = 0; i < n; ++i)
          to.coefficients._buffer[(w * planner::kAxisCount + axis) * n + i] =
              vehicle.axes[axis].coefficients(w)[i];
    to.cost = vehicle.cost;
    to.yaw_cost = vehicle.yaw_cost;
    to.nearest_limit = copy_string("");
    if (const auto& report = vehicle.feasibility) {
      to.verdict = static_cast<int32_t>(report->verdict);
      if (const planner::Peak* worst = report->worst()) {
        dds_string_free(to.nearest_limit);
        to.nearest_limit = copy_string(worst->quantity);
        to.nearest_limit_excess = worst->excess();
      }
    }
    if (vehicle.clearance) to.has_clearance = true, to.clearance = vehicle.clearance->clearance;
    if (const auto& search = vehicle.obstacle_search) {
      reply.gap = std::max(reply.gap, search->gap);
      reply.bound += search->bound;
    } else {
      reply.bound += vehicle.cost;
    }
  }
  if (!plan.team) return;
  if (const auto& search = plan.team->search) reply.gap = search->gap, reply.bound = search->bound;
  allocate(reply.pairs, plan.team->pairs.size());
  for (size_t p = 0; p < plan.team->pairs.size(); ++p) {
    const planner::PairSeparation& pair = plan.team->pairs[p];
    reply.pairs._buffer[p] = {.a = copy_string(pair.a),
                              .b = copy_string(pair.b),
                              .distance = pair.distance,
                              .distance_bound = pair.distance_bound,
                              .slack = pair.slack,
                              .collision = pair.collision};
  }
}

std::optional<planner::Plan> read_reply(const snapplan_msg_PlanReply& reply, std::string& error) {
  planner::Plan plan;
  if (reply.status < 0 || reply.status > static_cast<int32_t>(planner::PlanStatus::kUnflyable)) {
    error = "reply status " + std::to_string(reply.status) + " is not a plan status";
    return std::nullopt;
  }
  plan.status = static_cast<planner::PlanStatus>(reply.status);
  plan.message = text_of(reply.message);
  for (uint32_t e = 0; e < reply.reasons._length; ++e)
    plan.errors.push_back({text_of(reply.reasons._buffer[e].path), text_of(reply.reasons._buffer[e].reason)});
  plan.cost = reply.cost;
  plan.solve_time_s = reply.solve_time_s;
  plan.basis = basis_of(reply.basis);
  if (reply.pairs._length > 0) {
    plan.team.emplace();
    for (uint32_t p = 0; p < reply.pairs._length; ++p) {
      const snapplan_msg_PairResult& from = reply.pairs._buffer[p];
      planner::PairSeparation& pair = plan.team->pairs.emplace_back();
      pair.a = text_of(from.a);
      pair.b = text_of(from.b);
      pair.distance = from.distance;
      pair.distance_bound = from.distance_bound;
      pair.slack = from.slack;
      pair.collision = from.collision;
    }
  }
  const int n = plan.basis.coefficients;
  try {
    for (uint32_t v = 0; v < reply.vehicles._length; ++v) {
      const snapplan_msg_VehicleResult& from = reply.vehicles._buffer[v];
      planner::VehiclePlan vehicle;
      vehicle.id = text_of(from.id);
      vehicle.model = text_of(from.model);
      vehicle.cost = from.cost;
      vehicle.yaw_cost = from.yaw_cost;
      const std::vector<double> knots(from.knots._buffer, from.knots._buffer + from.knots._length);
      const size_t segments = knots.size() < 2 ? 0 : knots.size() - 1;
      if (segments == 0 || from.coefficients._length != segments * planner::kAxisCount * n) {
        error = "vehicle " + vehicle.id + ": the coefficients do not match the knots and the basis";
        return std::nullopt;
      }
      for (int axis = 0; axis < planner::kAxisCount; ++axis) {
        std::vector<Eigen::VectorXd> coefficients;
        for (size_t w = 0; w < segments; ++w)
          coefficients.push_back(Eigen::Map<const Eigen::VectorXd>(
              from.coefficients._buffer + (w * planner::kAxisCount + axis) * n, n));
        vehicle.axes.emplace_back(planner::LegendreBasis::get(n, plan.basis.minimized_derivative(axis)),
                                  knots, std::move(coefficients));
      }
      plan.vehicles.push_back(std::move(vehicle));
    }
  } catch (const std::invalid_argument& e) {
    error = e.what();
    return std::nullopt;
  }
  return plan;
}

bool plan_answers(const snapplan_msg_PlanRequest& request, const planner::Plan& plan, std::string& why) {
  if (plan.vehicles.empty()) return true;
  if (plan.vehicles.size() != request.vehicles._length) {
    why = "the plan has " + std::to_string(plan.vehicles.size()) + " vehicle(s), the request " +
          std::to_string(request.vehicles._length);
    return false;
  }
  for (uint32_t v = 0; v < request.vehicles._length; ++v) {
    const snapplan_msg_Vehicle& asked = request.vehicles._buffer[v];
    const planner::VehiclePlan& planned = plan.vehicles[v];
    if (planned.id != text_of(asked.id)) {
      why = "vehicle " + std::to_string(v) + " is \"" + planned.id + "\" in the plan, \"" +
            text_of(asked.id) + "\" in the request";
      return false;
    }
    const long segments = static_cast<long>(asked.keyframes._length) - 1 + (asked.intercept.set ? 1 : 0);
    for (const planner::PiecewisePolynomial& axis : planned.axes)
      if (axis.segment_count() != segments) {
        why = "vehicle \"" + planned.id + "\" has " + std::to_string(axis.segment_count()) +
              " segment(s) in the plan, " + std::to_string(segments) + " in the request";
        return false;
      }
  }
  return true;
}

}  // namespace snapplan::idl
