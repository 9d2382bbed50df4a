#pragma once
// Building a Problem in code, with the defaults of a problem file (problem_file.h,
// apply_end_defaults): the first and last keyframes of a vehicle rest — every derivative of
// order 1..k_r−1 and yaw 0 — unless a value is given; give std::nullopt (kFree) to free one.
// Interior keyframes fix only what is given.
//
//   ProblemBuilder builder;                       // n_p = 10, minimum snap
//   builder.vehicle("quad")                       // model "hummingbird"
//       .keyframe(0.0, {0, 0, 1})
//       .keyframe(1.5, {1, 2, 1}).velocity({kFree, 0.0, kFree})
//       .keyframe(3.0, {2, 0, 1}).yaw(1.0);
//   const Problem problem = builder.build();      // validated; throws InvalidProblem
#include "snapplan/planner/model/problem.h"

#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace snapplan::planner {

inline constexpr std::nullopt_t kFree = std::nullopt;
using Vector3Values = std::array<std::optional<double>, 3>;  // x, y, z: a value or kFree

// validate() found errors: what() lists them, errors() has each with its path.
class InvalidProblem : public std::invalid_argument {
 public:
  explicit InvalidProblem(std::vector<ValidationError> errors);
  const std::vector<ValidationError>& errors() const { return errors_; }

 private:
  std::vector<ValidationError> errors_;
};

class VehicleBuilder {
 public:
  VehicleBuilder(std::string id, std::string model);

  // A keyframe at time t (s) at a position; the calls below apply to the latest keyframe.
  VehicleBuilder& keyframe(double t, const Vector3Values& position);
  VehicleBuilder& velocity(const Vector3Values& value) { return derivative(1, value); }
  VehicleBuilder& acceleration(const Vector3Values& value) { return derivative(2, value); }
  VehicleBuilder& jerk(const Vector3Values& value) { return derivative(3, value); }
  VehicleBuilder& derivative(int order, const Vector3Values& value);  // order 0..4
  VehicleBuilder& yaw(std::optional<double> yaw) { return yaw_derivative(0, yaw); }
  VehicleBuilder& yaw_hold();  // the yaw of the nearest earlier keyframe that fixes one
  VehicleBuilder& yaw_rate(std::optional<double> rate) { return yaw_derivative(1, rate); }
  VehicleBuilder& yaw_derivative(int order, std::optional<double> value);  // order 0..2
  VehicleBuilder& pinned();  // keep this time under segment-time optimisation
  // A keyframe without a time, after a first one: the times are allocated from limits() and
  // the plan made as fast as they allow (time_allocation.h). Every keyframe but the first
  // must then be a waypoint.
  VehicleBuilder& waypoint(const Vector3Values& position);
  // Roll and pitch (rad) here, optionally the mass-normalised thrust (attitude.h); needs yaw().
  VehicleBuilder& attitude(double roll, double pitch, std::optional<double> thrust = std::nullopt);
  VehicleBuilder& limits(const MotionLimits& limits);

  // On the segment that ends at the latest keyframe (§6.2.1 corridor, a polytope).
  VehicleBuilder& corridor(double half_width, Guarantee guarantee = Guarantee::kContinuous);
  VehicleBuilder& polytope(PolytopeCorridor polytope);  // its segment is set here
  // On every segment (bound.segments empty) or those listed.
  VehicleBuilder& bound(DerivativeBound bound);
  VehicleBuilder& weight(double mu);
  VehicleBuilder& parameters(const VehicleParameters& parameters);

  // The vehicle with its end defaults for `basis`.
  Vehicle build(const Basis& basis) const;

 private:
  int latest_segment() const;
  Keyframe& latest(const char* what);

  Vehicle vehicle_;
  std::vector<GivenValues> given_;  // per keyframe
};

class ProblemBuilder {
 public:
  explicit ProblemBuilder(Basis basis = {}) : basis_(basis) {}

  // A new vehicle; the reference stays valid as long as the builder.
  VehicleBuilder& vehicle(std::string id, std::string model = "hummingbird");
  ProblemBuilder& obstacle(Obstacle obstacle);
  ProblemBuilder& collision(const CollisionOptions& options);
  ProblemBuilder& time(const TimeOptimization& options);
  ProblemBuilder& team(const TeamOptions& options);

  // The problem, validated as the file reader validates (validate()).
  Problem build() const;

 private:
  Basis basis_;
  std::deque<VehicleBuilder> vehicles_;
  Problem rest_;  // obstacles, options
};

}  // namespace snapplan::planner
