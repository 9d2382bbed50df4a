#include "snapplan/planner/segment_times.h"

#include "snapplan/planner/min_snap_problem.h"
#include "snapplan/planner/nondimensional.h"
#include "snapplan/solvers/equality_qp.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace snapplan::planner {

DurationGradient position_cost_gradient(const Vehicle& vehicle, const Basis& basis) {
  if (vehicle.has_inequalities())
    throw std::invalid_argument("position_cost_gradient: vehicles with inequalities are not supported yet");
  if (vehicle.keyframes.size() < 2) throw std::invalid_argument("position_cost_gradient: needs two keyframes");
  const NondimensionalFrame frame(vehicle.keyframes);
  const int k = basis.minimize_derivative;
  const auto legendre = LegendreBasis::get(basis.coefficients, k);
  DurationGradient result;
  result.gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(frame.durations.size()));
  solvers::EqualityQpSolver solver({.ordering = solvers::KktOrdering::kBanded});
  for (int axis = 0; axis < 3; ++axis) {
    const MinSnapProblem problem(legendre, frame.durations, fixed_pattern(vehicle.keyframes, axis));
    const Eigen::MatrixXd values = problem.constraint_values(frame.fixed_values(vehicle.keyframes, axis));
    const solvers::EqualityQpResult solved = solver.solve(
        problem.hessian(), problem.constraint_matrix(), Eigen::MatrixXd::Zero(problem.variable_count(), 1), values);
    ++result.solves;
    if (!solved.optimal())
      throw std::invalid_argument(std::string("position_cost_gradient: axis ") + axis_name(axis) + ": " +
                                  solved.brief());
    const Eigen::VectorXd x = solved.primal.col(0);
    const double factor = frame.cost_factor(axis, k);  // β₂² α^{1−2k}
    result.cost += factor * 0.5 * x.dot(problem.hessian() * x);
    result.gradient += (factor / frame.time_unit) * problem.duration_gradient(x, solved.multipliers.col(0));
  }
  return result;
}

bool SegmentTimeOptions::valid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(minimum_duration_fraction > 0.0 && minimum_duration_fraction < 1.0))
    return fail("minimum_duration_fraction must be in (0, 1)");
  if (max_iterations < 0) return fail("max_iterations must be non-negative");
  if (!(relative_tolerance > 0.0)) return fail("relative_tolerance must be positive");
  if (!(finite_difference_step > 0.0 && finite_difference_step < 0.1))
    return fail("finite_difference_step must be in (0, 0.1)");
  return true;
}

Vehicle with_durations(const Vehicle& vehicle, const std::vector<double>& durations) {
  Vehicle moved = vehicle;
  double t = vehicle.keyframes.front().time;
  for (size_t w = 0; w < durations.size(); ++w) moved.keyframes[w + 1].time = (t += durations[w]);
  moved.keyframes.back().time = vehicle.keyframes.back().time;  // the total stays exact
  return moved;
}

namespace {

// What both optimisers start from: m segments sharing the total time, each at least minimum.
struct SimplexProblem {
  int segments;
  double total, minimum;
  std::vector<double> initial_durations;

  SimplexProblem(const Vehicle& vehicle, const SegmentTimeOptions& options) {
    std::string why;
    if (!options.valid(&why)) throw std::invalid_argument("SegmentTimeOptions: " + why);
    const auto& keyframes = vehicle.keyframes;
    segments = static_cast<int>(keyframes.size()) - 1;
    total = keyframes.back().time - keyframes.front().time;
    minimum = options.minimum_duration_fraction * total / segments;
    for (int w = 0; w < segments; ++w) initial_durations.push_back(keyframes[w + 1].time - keyframes[w].time);
  }
  // An empty result that records where the optimisation starts.
  SegmentTimeResult start() const {
    SegmentTimeResult result;
    result.initial_durations = initial_durations;
    return result;
  }
};

}  // namespace

SegmentTimeResult optimize_segment_times(const Vehicle& vehicle, const Basis& basis,
                                         const SegmentTimeOptions& options) {
  const SimplexProblem simplex(vehicle, options);
  const int m = simplex.segments;
  const double total = simplex.total;
  const double minimum = simplex.minimum;
  SegmentTimeResult result = simplex.start();
  std::vector<double> durations = result.initial_durations;
  for (double& T : durations) T = std::max(T, minimum);  // a start outside the bounds is moved in
  const double sum = std::accumulate(durations.begin(), durations.end(), 0.0);
  for (double& T : durations) T *= total / sum;

  auto evaluate = [&](const std::vector<double>& T) {
    DurationGradient g = position_cost_gradient(with_durations(vehicle, T), basis);
    result.solves += g.solves;
    return g;
  };
  // −P∇f: exact, or from the thesis's forward differences along g_i.
  auto descent_direction = [&](const std::vector<double>& T, const DurationGradient& at) {
    Eigen::VectorXd derivative(m);
    if (options.gradient == SegmentTimeGradient::kExact) {
      derivative = at.gradient;
    } else {
      const double h = options.finite_difference_step * total / m;
      for (int i = 0; i < m; ++i) {
        std::vector<double> moved = T;
        for (int j = 0; j < m; ++j) moved[j] += h * (j == i ? 1.0 : -1.0 / (m - 1));
        derivative[i] = (evaluate(moved).cost - at.cost) / h;  // ∇_{g_i} f = g_iᵀ∇f
      }
    }
    Eigen::VectorXd direction = -(derivative.array() - derivative.mean()).matrix();
    return direction;  // Σ = 0; for differences, ∝ −P∇f with the factor m/(m−1)
  };

  DurationGradient current = evaluate(durations);
  result.cost_history.push_back(current.cost);
  double step = 1.0;  // grows and shrinks with the line search
  for (; result.iterations < options.max_iterations; ++result.iterations) {
    if (m < 2) {
      result.converged = true;
      break;
    }
    const Eigen::VectorXd direction = descent_direction(durations, current);
    // The predicted slope ∇f·d: exact, or, from differences (d = −m/(m−1) P∇f), −(m−1)/m ‖d‖².
    const double slope = options.gradient == SegmentTimeGradient::kExact
                             ? current.gradient.dot(direction)
                             : -(m - 1.0) / m * direction.squaredNorm();
    if (!(slope < 0.0)) {
      result.converged = true;  // stationary on the simplex
      break;
    }
    // The largest step that keeps every T_w ≥ minimum.
    double largest = std::numeric_limits<double>::infinity();
    for (int w = 0; w < m; ++w)
      if (direction[w] < 0.0) largest = std::min(largest, (durations[w] - minimum) / -direction[w]);
    double trial_step = std::min(2.0 * step, largest);
    bool accepted = false;
    std::vector<double> trial(m);
    DurationGradient at_trial;
    for (int halving = 0; halving < 60 && trial_step > 0.0; ++halving, trial_step *= 0.5) {
      for (int w = 0; w < m; ++w) trial[w] = std::max(minimum, durations[w] + trial_step * direction[w]);
      const double trial_sum = std::accumulate(trial.begin(), trial.end(), 0.0);
      for (double& T : trial) T *= total / trial_sum;
      at_trial = evaluate(trial);
      if (at_trial.cost <= current.cost + 1e-4 * trial_step * slope) {  // Armijo
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      result.converged = true;  // no decrease left at machine precision
      break;
    }
    step = trial_step;
    const double decrease = (current.cost - at_trial.cost) / current.cost;
    durations = trial;
    current = at_trial;
    result.cost_history.push_back(current.cost);
    if (decrease < options.relative_tolerance) {
      result.converged = true;
      ++result.iterations;
      break;
    }
  }
  result.durations = durations;
  return result;
}

SegmentTimeResult optimize_segment_times_lbfgs(const Vehicle& vehicle, const Basis& basis,
                                               const SegmentTimeOptions& options) {
  const SimplexProblem simplex(vehicle, options);
  const int m = simplex.segments;
  const double total = simplex.total;
  const double minimum = simplex.minimum;
  const double free_time = total - m * minimum;  // shared out by the softmax
  SegmentTimeResult result = simplex.start();

  // z from the initial durations (clamped to the bounds): u_w ∝ T_w − T_min.
  Eigen::VectorXd z(m);
  for (int w = 0; w < m; ++w) z[w] = std::log(std::max(result.initial_durations[w] - minimum, 1e-6 * free_time));
  auto durations_of = [&](const Eigen::VectorXd& zz, Eigen::VectorXd& u) {
    u = (zz.array() - zz.maxCoeff()).exp();
    u /= u.sum();
    std::vector<double> T(m);
    for (int w = 0; w < m; ++w) T[w] = minimum + free_time * u[w];
    return T;
  };
  struct Point {
    double cost;
    Eigen::VectorXd gradient;  // ∂f/∂z
    std::vector<double> durations;
  };
  auto evaluate = [&](const Eigen::VectorXd& zz) {
    Eigen::VectorXd u;
    std::vector<double> T = durations_of(zz, u);
    const DurationGradient g = position_cost_gradient(with_durations(vehicle, T), basis);
    result.solves += g.solves;
    const double mean = u.dot(g.gradient);
    return Point{g.cost, (free_time * u.array() * (g.gradient.array() - mean)).matrix(), std::move(T)};
  };

  Point current = evaluate(z);
  result.cost_history.push_back(current.cost);
  result.converged = m < 2;  // one segment: nothing to optimise
  std::vector<Eigen::VectorXd> steps, changes;  // s_k = Δz, y_k = Δ∇f
  for (; result.iterations < options.max_iterations && m >= 2; ++result.iterations) {
    // Two-loop recursion for −H∇f.
    Eigen::VectorXd q = current.gradient;
    std::vector<double> alphas(steps.size());
    for (size_t i = steps.size(); i-- > 0;) {
      alphas[i] = steps[i].dot(q) / changes[i].dot(steps[i]);
      q -= alphas[i] * changes[i];
    }
    if (!steps.empty()) q *= steps.back().dot(changes.back()) / changes.back().squaredNorm();
    else q *= 0.5 / std::max(q.lpNorm<Eigen::Infinity>(), 1e-300);  // first step: |Δz| ≤ 0.5
    for (size_t i = 0; i < steps.size(); ++i) q += steps[i] * (alphas[i] - changes[i].dot(q) / changes[i].dot(steps[i]));
    Eigen::VectorXd direction = -q;
    double slope = current.gradient.dot(direction);
    if (!(slope < 0.0)) {  // not a descent direction: restart from the gradient
      steps.clear();
      changes.clear();
      direction = -current.gradient / std::max(1.0, current.gradient.norm());
      slope = current.gradient.dot(direction);
      if (!(slope < 0.0)) {
        result.converged = true;
        break;
      }
    }
    double step = 1.0;
    bool accepted = false;
    Point trial;
    for (int halving = 0; halving < 60; ++halving, step *= 0.5) {
      trial = evaluate(z + step * direction);
      if (trial.cost <= current.cost + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      result.converged = true;
      break;
    }
    const Eigen::VectorXd s_k = step * direction, y_k = trial.gradient - current.gradient;
    if (s_k.dot(y_k) > 1e-12 * s_k.norm() * y_k.norm()) {  // keep the update positive definite
      steps.push_back(s_k);
      changes.push_back(y_k);
      if (steps.size() > 8) {
        steps.erase(steps.begin());
        changes.erase(changes.begin());
      }
    }
    z += s_k;
    const double decrease = (current.cost - trial.cost) / current.cost;
    current = std::move(trial);
    result.cost_history.push_back(current.cost);
    if (decrease < options.relative_tolerance) {
      result.converged = true;
      ++result.iterations;
      break;
    }
  }
  result.durations = m >= 2 ? current.durations : result.initial_durations;
  return result;
}

}  // namespace snapplan::planner
