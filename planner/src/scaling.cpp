#include "snapplan/planner/scaling.h"

#include "snapplan/planner/feasibility.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace snapplan::planner {

Eigen::VectorXd scaled_coefficients(const LegendreBasis& basis, const Eigen::VectorXd& coefficients,
                                    double time_scale, double space_scale, double space_shift) {
  const int n = basis.coefficients();
  const int k = basis.minimized_derivative();
  Eigen::VectorXd c = coefficients;
  const double legendre_factor = space_scale * integer_power(time_scale, -k);
  for (int p = 0; p < n - k; ++p) c[p] *= legendre_factor;
  for (int j = 0; j < k; ++j) c[n - k + j] *= space_scale * integer_power(time_scale, -j);
  c[n - k] += space_shift;
  return c;
}

PiecewisePolynomial time_scaled(const PiecewisePolynomial& polynomial, double alpha, double origin) {
  if (!(alpha > 0.0) || !std::isfinite(alpha) || !std::isfinite(origin))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  std::vector<double> knots = polynomial.knots();
  for (double& t : knots) t = origin + alpha * (t - origin);
  std::vector<Eigen::VectorXd> coefficients;
  for (int w = 0; w < polynomial.segment_count(); ++w)
    coefficients.push_back(scaled_coefficients(polynomial.basis(), polynomial.coefficients(w), alpha, 1.0, 0.0));
  return PiecewisePolynomial(polynomial.shared_basis(), std::move(knots), std::move(coefficients));
}

PiecewisePolynomial space_mapped(const PiecewisePolynomial& polynomial, double scale, double shift) {
  if (!std::isfinite(scale) || !std::isfinite(shift))
    throw std::invalid_argument("space_mapped: scale and shift must be finite");
  std::vector<Eigen::VectorXd> coefficients;
  for (int w = 0; w < polynomial.segment_count(); ++w)
    coefficients.push_back(scaled_coefficients(polynomial.basis(), polynomial.coefficients(w), 1.0, scale, shift));
  return PiecewisePolynomial(polynomial.shared_basis(), polynomial.knots(), std::move(coefficients));
}

VehiclePlan time_scaled(const VehiclePlan& plan, double alpha) {
  if (!(alpha > 0.0) || !std::isfinite(alpha))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  VehiclePlan scaled = plan;
  const double origin = plan.start_time();
  for (PiecewisePolynomial& axis : scaled.axes) axis = time_scaled(axis, alpha, origin);
  scaled.cost = 0.0;
  for (int axis = 0; axis < 3; ++axis) scaled.cost += scaled.axes[axis].cost();
  scaled.yaw_cost = scaled.axis(Axis::kYaw).cost();
  // Corridors and polytopes constrain the path, which time scaling keeps: their dense check
  // still holds. Derivative bounds scale by α⁻ᵈ: that check no longer applies.
  scaled.constraint_violation.derivative_bound.reset();
  scaled.feasibility.reset();
  scaled.safety.reset();
  scaled.clearance.reset();  // obstacles may move: the check belongs to the times it was made at
  return scaled;
}

Plan time_scaled(const Plan& plan, double alpha) {
  if (!plan.ok()) throw std::invalid_argument("time_scaled: only an optimal plan can be scaled");
  if (!(alpha > 0.0) || !std::isfinite(alpha))
    throw std::invalid_argument("time_scaled: the time scale must be positive and finite");
  Plan scaled = plan;
  scaled.cost = 0.0;
  scaled.yaw_cost = 0.0;
  bool dropped_bound_check = false, dropped_clearance = false;
  for (VehiclePlan& vehicle : scaled.vehicles) {
    dropped_bound_check |= vehicle.constraint_violation.derivative_bound.has_value();
    dropped_clearance |= vehicle.clearance.has_value();
    const bool had_feasibility = vehicle.feasibility.has_value();
    vehicle = time_scaled(vehicle, alpha);
    if (had_feasibility)
      vehicle.feasibility = analyze_feasibility(vehicle, vehicle_model(vehicle.model, vehicle.parameters));
    scaled.cost += vehicle.cost;
    scaled.yaw_cost += vehicle.yaw_cost;
  }
  std::ostringstream message;
  message << "time-scaled by " << alpha << " from an optimal plan (exact map, no re-solve)";
  if (dropped_bound_check) message << "; derivative bounds were not re-checked (they scale by alpha^-d)";
  if (dropped_clearance) message << "; the obstacle clearance check was dropped (obstacles may move): plan again to check";
  scaled.message = message.str();
  return scaled;
}

}  // namespace snapplan::planner
