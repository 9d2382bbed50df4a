#include "snapplan/planner/model/problem_builder.h"
#include "snapplan/planner/model/time_allocation.h"

#include "snapplan/planner/model/validation.h"

namespace snapplan::planner {

namespace {

std::string listed(const std::vector<ValidationError>& errors) {
  std::string text = "invalid problem: " + std::to_string(errors.size()) + " error(s)";
  for (const ValidationError& error : errors) text += "\n  " + to_string(error);
  return text;
}

}  // namespace

InvalidProblem::InvalidProblem(std::vector<ValidationError> errors)
    : std::invalid_argument(listed(errors)), errors_(std::move(errors)) {}

VehicleBuilder::VehicleBuilder(std::string id, std::string model) {
  vehicle_.id = std::move(id);
  vehicle_.model = std::move(model);
}

VehicleBuilder& VehicleBuilder::keyframe(double t, const Vector3Values& position) {
  if (vehicle_.allocate_times)
    throw std::logic_error("VehicleBuilder::keyframe: after a waypoint every keyframe is a waypoint");
  Keyframe keyframe;
  keyframe.time = t;
  vehicle_.keyframes.push_back(keyframe);
  given_.push_back({});
  return derivative(0, position);
}

VehicleBuilder& VehicleBuilder::waypoint(const Vector3Values& position) {
  if (vehicle_.keyframes.empty())
    throw std::logic_error("VehicleBuilder::waypoint: the first keyframe needs a time");
  Keyframe keyframe;
  keyframe.time = vehicle_.keyframes.back().time + 1.0;  // a placeholder until build()
  vehicle_.keyframes.push_back(keyframe);
  given_.push_back({});
  vehicle_.allocate_times = true;
  return derivative(0, position);
}

VehicleBuilder& VehicleBuilder::attitude(double roll, double pitch, std::optional<double> thrust) {
  latest("attitude").attitude = Attitude{roll, pitch, thrust};
  for (int axis = 0; axis < 3; ++axis) given_.back()[axis][2] = true;  // not the end default
  return *this;
}

VehicleBuilder& VehicleBuilder::limits(const MotionLimits& limits) {
  vehicle_.limits = limits;
  return *this;
}

Keyframe& VehicleBuilder::latest(const char* what) {
  if (vehicle_.keyframes.empty())
    throw std::logic_error(std::string("VehicleBuilder::") + what + ": add a keyframe first");
  return vehicle_.keyframes.back();
}

VehicleBuilder& VehicleBuilder::derivative(int order, const Vector3Values& value) {
  if (order < 0 || order > kMaxFixedOrder)
    throw std::invalid_argument("VehicleBuilder::derivative: order 0..4");
  Keyframe& keyframe = latest("derivative");
  for (int axis = 0; axis < 3; ++axis) {
    keyframe.fixed[axis][order] = value[axis];
    given_.back()[axis][order] = true;
  }
  return *this;
}

VehicleBuilder& VehicleBuilder::yaw_derivative(int order, std::optional<double> value) {
  if (order < 0 || order > 2) throw std::invalid_argument("VehicleBuilder::yaw_derivative: order 0..2");
  constexpr int yaw = static_cast<int>(Axis::kYaw);
  latest("yaw_derivative").fixed[yaw][order] = value;
  given_.back()[yaw][order] = true;
  return *this;
}

VehicleBuilder& VehicleBuilder::yaw_hold() {
  constexpr int yaw = static_cast<int>(Axis::kYaw);
  Keyframe& keyframe = latest("yaw_hold");
  keyframe.yaw_hold = true;
  keyframe.fixed[yaw][0].reset();
  given_.back()[yaw][0] = true;
  return *this;
}

VehicleBuilder& VehicleBuilder::pinned() {
  latest("pinned").time_fixed = true;
  return *this;
}

int VehicleBuilder::latest_segment() const {
  if (vehicle_.keyframes.size() < 2)
    throw std::logic_error("VehicleBuilder: a segment constraint needs the keyframe that ends its segment");
  return static_cast<int>(vehicle_.keyframes.size()) - 2;
}

VehicleBuilder& VehicleBuilder::corridor(double half_width, Guarantee guarantee) {
  vehicle_.corridors.push_back(
      {.segment = latest_segment(), .half_width = half_width, .guarantee = guarantee});
  return *this;
}

VehicleBuilder& VehicleBuilder::polytope(PolytopeCorridor polytope) {
  polytope.segment = latest_segment();
  vehicle_.polytopes.push_back(std::move(polytope));
  return *this;
}

VehicleBuilder& VehicleBuilder::bound(DerivativeBound bound) {
  vehicle_.bounds.push_back(std::move(bound));
  return *this;
}

VehicleBuilder& VehicleBuilder::weight(double mu) {
  vehicle_.weight = mu;
  return *this;
}

VehicleBuilder& VehicleBuilder::parameters(const VehicleParameters& parameters) {
  vehicle_.parameters = parameters;
  return *this;
}

Vehicle VehicleBuilder::build(const Basis& basis) const {
  Vehicle vehicle = vehicle_;
  if (!vehicle.keyframes.empty()) {
    apply_end_defaults(vehicle.keyframes.front(), given_.front(), basis);
    apply_end_defaults(vehicle.keyframes.back(), given_.back(), basis);
  }
  // As the file reader does: waypoints get their times before validation (or keep the
  // placeholders, and validation says what allocation lacks).
  if (vehicle.allocate_times) allocate_times(vehicle);
  return vehicle;
}

VehicleBuilder& ProblemBuilder::vehicle(std::string id, std::string model) {
  return vehicles_.emplace_back(std::move(id), std::move(model));
}

ProblemBuilder& ProblemBuilder::obstacle(Obstacle obstacle) {
  rest_.obstacles.push_back(std::move(obstacle));
  return *this;
}

ProblemBuilder& ProblemBuilder::collision(const CollisionOptions& options) {
  rest_.collision = options;
  return *this;
}

ProblemBuilder& ProblemBuilder::time(const TimeOptimization& options) {
  rest_.time = options;
  return *this;
}

ProblemBuilder& ProblemBuilder::team(const TeamOptions& options) {
  rest_.team = options;
  return *this;
}

Problem ProblemBuilder::build() const {
  Problem problem = rest_;
  problem.basis = basis_;
  for (const VehicleBuilder& vehicle : vehicles_) problem.vehicles.push_back(vehicle.build(basis_));
  if (auto errors = validate(problem); !errors.empty()) throw InvalidProblem(std::move(errors));
  return problem;
}

}  // namespace snapplan::planner
