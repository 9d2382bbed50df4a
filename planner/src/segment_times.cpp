#include "snapplan/planner/segment_times.h"

#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/formulation/min_snap_problem.h"
#include "snapplan/planner/formulation/nondimensional.h"

#include "snapplan/solvers/slsqp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace snapplan::planner {

SegmentCostFunction::SegmentCostFunction(const Vehicle& vehicle, size_t index, const Basis& basis,
                                         QpBackend backend, RefinementOptions refinement, double yaw_weight)
    : vehicle_(vehicle),
      index_(index),
      basis_(basis),
      backend_(backend),
      refinement_(refinement),
      yaw_weight_(yaw_weight) {}

bool SegmentCostFunction::add_direct(const std::vector<int>& axes,
                                     const std::shared_ptr<const LegendreBasis>& basis,
                                     const NondimensionalFrame& frame, const std::vector<Keyframe>& keyframes,
                                     DirectMinSnapSolver& solver, double weight, DurationGradient& result) {
  std::vector<std::vector<FixedValues>> values;
  for (int axis : axes) values.push_back(frame.fixed_values(keyframes, axis));
  std::vector<const std::vector<FixedValues>*> fixed;
  for (const auto& column : values) fixed.push_back(&column);
  if (!solver.solve(basis, frame.durations, fixed_pattern(keyframes, axes.front()), fixed)) return false;
  const int k = basis->minimized_derivative();
  for (size_t a = 0; a < axes.size(); ++a) {
    const double factor = weight * frame.cost_factor(axes[a], k);  // β₂² α^{1−2k}
    result.cost += factor * solver.cost(static_cast<int>(a));
    result.gradient += (factor / frame.time_unit) * solver.duration_gradient(static_cast<int>(a));
  }
  return true;
}

DurationGradient SegmentCostFunction::evaluate(const std::vector<double>& durations) {
  // Interrupted (a deadline, a cancel): no solve; an optimiser sees a failed point and stops.
  if (refinement_.interrupted && refinement_.interrupted()) {
    DurationGradient stopped;
    stopped.status = PlanStatus::kSolverFailed;
    stopped.message = "interrupted";
    return stopped;
  }
  ++solves_;
  // Exactly the times t_0 + Σ T: f must be a function of T alone (no snapping here).
  Vehicle moved = vehicle_;
  double t = moved.keyframes.front().time;
  for (size_t w = 0; w < durations.size(); ++w) moved.keyframes[w + 1].time = (t += durations[w]);
  const auto& keyframes = moved.keyframes;
  NondimensionalFrame frame(keyframes);
  const int k = basis_.minimize_derivative;
  DurationGradient result;
  result.gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(durations.size()));
  auto fail = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = "vehicle \"" + vehicle_.id + "\": " + std::move(message);
    return result;
  };
  if (vehicle_.has_inequalities()) {
    frame.share_position_scale();
    // Refined as the planner refines (solve_refined): f is the cost the plan will have.
    const RefinedSolve refined = solve_refined(moved, index_, basis_, frame, backend_, refinement_,
                                               refined_before_ ? std::vector<int>{} : active_set_);
    const JointPositionQp& joint = refined.qp;
    const solvers::QpResult& solved = refined.result;
    refined_before_ = refined.rounds > 0 || refined.lazy_passes > 0;
    if (solved.status == solvers::QpStatus::kInfeasible)
      return fail(PlanStatus::kInfeasible, "the constraints cannot all hold at these segment times");
    if (!solved.optimal()) return fail(PlanStatus::kSolverFailed, solved.brief());
    active_set_ = solved.active_set;
    const double factor = frame.cost_factor(0, k);  // one position scale: one factor
    result.cost = factor * joint.nondimensional_cost(solved.primal);
    result.gradient = (factor / frame.time_unit) * joint.duration_gradient(solved);
  } else {
    const auto legendre = LegendreBasis::get(basis_.coefficients, k);
    for (const std::vector<int>& axes : position_axes_by_pattern(keyframes))
      if (!add_direct(axes, legendre, frame, keyframes, solver_, 1.0, result))
        return fail(PlanStatus::kSolverFailed,
                    std::string("axis ") + axis_name(axes.front()) + ": " + solver_.message());
  }
  if (yaw_weight_ > 0.0 &&
      !add_direct({static_cast<int>(Axis::kYaw)},
                  LegendreBasis::get(basis_.coefficients, basis_.yaw_minimize_derivative), frame, keyframes,
                  yaw_solver_, yaw_weight_, result))
    return fail(PlanStatus::kSolverFailed, "yaw: " + yaw_solver_.message());
  result.status = PlanStatus::kOptimal;
  return result;
}

bool SegmentTimeOptions::valid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(time_penalty >= 0.0 && std::isfinite(time_penalty)))
    return fail("time_penalty must be finite and non-negative");
  if (!(yaw_weight >= 0.0 && std::isfinite(yaw_weight)))
    return fail("yaw_weight must be finite and non-negative");
  if (!(minimum_duration_fraction > 0.0 && minimum_duration_fraction < 1.0))
    return fail("minimum_duration_fraction must be in (0, 1)");
  if (max_iterations < 0) return fail("max_iterations must be non-negative");
  if (!(relative_tolerance > 0.0)) return fail("relative_tolerance must be positive");
  if (!(finite_difference_step > 0.0 && finite_difference_step < 0.1))
    return fail("finite_difference_step must be in (0, 0.1)");
  return true;
}

SegmentTimeOptions segment_time_options(const TimeOptimization& time) {
  SegmentTimeOptions options;
  options.method = time.method;
  options.time_penalty = time.time_penalty;
  options.yaw_weight = time.yaw_weight;
  return options;
}

FastestOutcome fastest_durations(const Vehicle& vehicle, size_t index, const Basis& basis, QpBackend backend,
                                 RefinementOptions refinement) {
  FastestOutcome outcome;
  std::vector<double> durations;
  for (size_t w = 0; w + 1 < vehicle.keyframes.size(); ++w)
    durations.push_back(vehicle.keyframes[w + 1].time - vehicle.keyframes[w].time);
  const double shortest = *std::min_element(durations.begin(), durations.end());
  const double total = vehicle.keyframes.back().time - vehicle.keyframes.front().time;
  refinement.rounds = std::min(refinement.rounds, kFastestRefinementRounds);
  SegmentCostFunction cost(vehicle, index, basis, backend, refinement);
  auto scaled = [&](double s) {
    std::vector<double> result = durations;
    for (double& d : result) d *= s;
    return result;
  };
  auto feasible = [&](double s, std::string* why) {
    const DurationGradient at = cost.evaluate(scaled(s));
    if (at.status != PlanStatus::kOptimal && at.status != PlanStatus::kInfeasible)
      throw std::runtime_error(at.message);  // a solver failure is no answer about feasibility
    if (why) *why = at.message;
    return at.ok();
  };
  double low = 1.0, high = 1.0;
  try {
    std::string why;
    if (feasible(1.0, &why)) {
      while (shortest * low / 2.0 >= kMinSegmentDuration && feasible(low / 2.0, nullptr)) low /= 2.0;
      high = low;
      low = shortest * low / 2.0 >= kMinSegmentDuration ? low / 2.0 : high;
    } else {
      while (feasible(high *= 2.0, nullptr) == false)
        if (total * high > kMaxMagnitude) {
          outcome.status = PlanStatus::kInfeasible;
          outcome.message = "vehicle \"" + vehicle.id +
                            "\": its limits cannot be met at any time scale up to " +
                            std::to_string(total * high) + " s (" + why + ")";
          return outcome;
        }
      low = high / 2.0;
    }
    while (high / low - 1.0 > kFastestTolerance) {
      const double middle = std::sqrt(low * high);
      (feasible(middle, nullptr) ? high : low) = middle;
    }
  } catch (const std::runtime_error& e) {
    outcome.status = PlanStatus::kSolverFailed;
    outcome.message = e.what();
    return outcome;
  }
  outcome.status = PlanStatus::kOptimal;
  outcome.scale = high;
  outcome.durations = scaled(high);
  outcome.solves = cost.solves();
  return outcome;
}

Vehicle with_durations(const Vehicle& vehicle, const std::vector<double>& durations, bool keep_end) {
  Vehicle moved = vehicle;
  auto& keyframes = moved.keyframes;
  double t = keyframes.front().time;
  for (size_t w = 0; w < durations.size(); ++w) {
    t += durations[w];
    const bool pinned = keyframes[w + 1].time_fixed || (keep_end && w + 2 == keyframes.size());
    if (!pinned) keyframes[w + 1].time = t;
  }
  return moved;
}

namespace {

// The feasible durations (see the header): groups of segments between pinned keyframes and
// the minimum of each segment.
struct TimeGroups {
  struct Group {
    int begin, end;  // segments [begin, end)
    bool fixed_sum;
    double sum;  // s: the span kept (fixed_sum), or the initial one
  };
  std::vector<Group> groups;
  std::vector<double> minimum;

  TimeGroups(const std::vector<Keyframe>& keyframes, bool free_end, double fraction) {
    const int m = static_cast<int>(keyframes.size()) - 1;
    std::vector<int> pinned{0};
    for (int i = 1; i <= m; ++i)
      if (keyframes[i].time_fixed || (i == m && !free_end)) pinned.push_back(i);
    for (size_t b = 0; b + 1 < pinned.size(); ++b)
      groups.push_back(
          {pinned[b], pinned[b + 1], true, keyframes[pinned[b + 1]].time - keyframes[pinned[b]].time});
    if (pinned.back() < m)
      groups.push_back({pinned.back(), m, false, keyframes[m].time - keyframes[pinned.back()].time});
    minimum.resize(m);
    for (const Group& g : groups)
      for (int w = g.begin; w < g.end; ++w)
        minimum[w] = std::max(fraction * g.sum / (g.end - g.begin), kMinSegmentDuration);
  }

  // T moved onto the feasible set after rounding: at least the minimum, and each fixed sum
  // exact, its rounding error given to the group's longest segment.
  void restore(std::vector<double>& T) const {
    for (size_t w = 0; w < T.size(); ++w) T[w] = std::max(T[w], minimum[w]);
    for (const Group& g : groups) {
      if (!g.fixed_sum) continue;
      const auto first = T.begin() + g.begin, last = T.begin() + g.end;
      const double sum = std::accumulate(first, last, 0.0);
      if (sum > g.sum) {  // shrink the segments above their minima in proportion
        double spare = 0.0;
        for (auto it = first; it != last; ++it) spare += *it - minimum[it - T.begin()];
        for (auto it = first; it != last; ++it)
          *it -= (sum - g.sum) * (*it - minimum[it - T.begin()]) / spare;
      }
      *std::max_element(first, last) += g.sum - std::accumulate(first, last, 0.0);
    }
  }

  // −P ĝ: minus the mean over each fixed-sum group, with the segments at their minimum that
  // would shrink further held out (repeatedly, as holding one out changes the mean).
  Eigen::VectorXd descent_direction(const Eigen::VectorXd& g, const std::vector<double>& T) const {
    const int m = static_cast<int>(T.size());
    std::vector<bool> held(m, false);
    Eigen::VectorXd d(m);
    for (bool changed = true; changed;) {
      for (const Group& group : groups) {
        double mean = 0.0;
        int count = 0;
        for (int w = group.begin; w < group.end; ++w)
          if (!held[w]) mean += g[w], ++count;
        mean = group.fixed_sum && count > 0 ? mean / count : 0.0;
        for (int w = group.begin; w < group.end; ++w) d[w] = held[w] ? 0.0 : -(g[w] - mean);
      }
      changed = false;
      for (int w = 0; w < m; ++w)
        if (!held[w] && d[w] < 0.0 && T[w] <= minimum[w] * (1.0 + 1e-12)) held[w] = changed = true;
    }
    return d;
  }

  double total(const std::vector<double>& T) const { return std::accumulate(T.begin(), T.end(), 0.0); }
};

// One evaluation of the objective f(T) + k_T Σ T.
struct Point {
  std::vector<double> durations;
  DurationGradient value;
  double objective = 0.0;
  Eigen::VectorXd gradient;  // of the objective in T
};

// The L-BFGS chart of the feasible durations (the header's kLbfgs): T = T_min + F_g
// softmax(z_g) on each fixed-sum group of several segments (F_g its time above the minima),
// T = T_min + exp(z) on free segments; a fixed-sum group of one segment cannot move.
class SoftmaxChart {
 public:
  SoftmaxChart(const TimeGroups& groups, const std::vector<double>& durations)
      : groups_(groups), variable_(durations.size(), -1) {
    for (const auto& g : groups_.groups)
      if (movable(g))
        for (int w = g.begin; w < g.end; ++w) variable_[w] = count_++;
    start_.resize(count_);
    for (const auto& g : groups_.groups)
      for (int w = g.begin; w < g.end; ++w)
        if (variable_[w] >= 0)
          start_[variable_[w]] = std::log(std::max(durations[w] - groups_.minimum[w], 1e-6 * spare(g)));
  }
  int count() const { return count_; }
  const Eigen::VectorXd& start() const { return start_; }

  // T(z); segments that cannot move keep their value in `base`.
  std::vector<double> durations(const Eigen::VectorXd& z, const std::vector<double>& base) const {
    std::vector<double> T = base;
    for (const auto& g : groups_.groups) {
      if (!movable(g)) continue;
      if (!g.fixed_sum) {
        for (int w = g.begin; w < g.end; ++w) T[w] = groups_.minimum[w] + std::exp(z[variable_[w]]);
        continue;
      }
      double top = -std::numeric_limits<double>::infinity(), sum = 0.0;
      for (int w = g.begin; w < g.end; ++w) top = std::max(top, z[variable_[w]]);
      for (int w = g.begin; w < g.end; ++w) sum += std::exp(z[variable_[w]] - top);
      for (int w = g.begin; w < g.end; ++w)
        T[w] = groups_.minimum[w] + spare(g) * std::exp(z[variable_[w]] - top) / sum;
    }
    groups_.restore(T);
    return T;
  }

  // ∂objective/∂z from ∂objective/∂T at durations T (the chain rule through the chart).
  Eigen::VectorXd gradient(const std::vector<double>& T, const Eigen::VectorXd& dT) const {
    Eigen::VectorXd gz(count_);
    for (const auto& g : groups_.groups) {
      if (!movable(g)) continue;
      if (!g.fixed_sum) {
        for (int w = g.begin; w < g.end; ++w) gz[variable_[w]] = (T[w] - groups_.minimum[w]) * dT[w];
        continue;
      }
      const double free_time = spare(g);
      double mean = 0.0;  // Σ u_i ĝ_i, u_i = (T_i − T_min,i)/F_g
      for (int w = g.begin; w < g.end; ++w) mean += (T[w] - groups_.minimum[w]) / free_time * dT[w];
      for (int w = g.begin; w < g.end; ++w) gz[variable_[w]] = (T[w] - groups_.minimum[w]) * (dT[w] - mean);
    }
    return gz;
  }

 private:
  static bool movable(const TimeGroups::Group& g) { return !g.fixed_sum || g.end - g.begin > 1; }
  double spare(const TimeGroups::Group& g) const {
    double s = g.sum;
    for (int w = g.begin; w < g.end; ++w) s -= groups_.minimum[w];
    return s;
  }

  const TimeGroups& groups_;
  std::vector<int> variable_;  // z index of each segment, −1 when it cannot move
  int count_ = 0;
  Eigen::VectorXd start_;
};

// The L-BFGS memory (the last 8 pairs s_k = Δz, y_k = Δ∇) and its two-loop recursion.
class LbfgsMemory {
 public:
  // −H∇ for the current inverse-Hessian estimate; the first step is scaled to |Δz| ≤ 0.5.
  Eigen::VectorXd direction(const Eigen::VectorXd& gradient) const {
    Eigen::VectorXd q = gradient;
    std::vector<double> alphas(steps_.size());
    for (size_t i = steps_.size(); i-- > 0;) {
      alphas[i] = steps_[i].dot(q) / changes_[i].dot(steps_[i]);
      q -= alphas[i] * changes_[i];
    }
    if (!steps_.empty())
      q *= steps_.back().dot(changes_.back()) / changes_.back().squaredNorm();
    else
      q *= 0.5 / std::max(q.lpNorm<Eigen::Infinity>(), 1e-300);
    for (size_t i = 0; i < steps_.size(); ++i)
      q += steps_[i] * (alphas[i] - changes_[i].dot(q) / changes_[i].dot(steps_[i]));
    return -q;
  }
  // Keeps the pair when it keeps the update positive definite.
  void update(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
    if (!(s.dot(y) > 1e-12 * s.norm() * y.norm())) return;
    steps_.push_back(s);
    changes_.push_back(y);
    if (steps_.size() > 8) {
      steps_.erase(steps_.begin());
      changes_.erase(changes_.begin());
    }
  }
  void clear() {
    steps_.clear();
    changes_.clear();
  }

 private:
  std::vector<Eigen::VectorXd> steps_, changes_;
};

class Optimizer {
 public:
  Optimizer(SegmentCostFunction& f, const TimeGroups& groups, const SegmentTimeOptions& options)
      : f_(f), groups_(groups), options_(options) {}

  Point evaluate(std::vector<double> T) const {
    Point p;
    p.value = f_.evaluate(T);
    p.durations = std::move(T);
    if (!p.value.ok()) {
      p.objective = std::numeric_limits<double>::infinity();
      return p;
    }
    p.objective = p.value.cost + options_.time_penalty * groups_.total(p.durations);
    p.gradient = p.value.gradient.array() + options_.time_penalty;
    return p;
  }

  // kFiniteDifference and kGradient: projected descent with Armijo backtracking.
  Point descend(Point current, SegmentTimeResult& result) const {
    const int m = static_cast<int>(current.durations.size());
    double step = -1.0;  // set from the first direction
    for (; result.iterations < options_.max_iterations; ++result.iterations) {
      const Eigen::VectorXd estimate =
          options_.method == SegmentTimeMethod::kGradient ? current.gradient : differences(current);
      const Eigen::VectorXd d = groups_.descent_direction(estimate, current.durations);
      const double slope = estimate.dot(d);  // = −‖d‖²
      if (!(slope < 0.0)) return converged(current, result);
      double largest = std::numeric_limits<double>::infinity();
      for (int w = 0; w < m; ++w)
        if (d[w] < 0.0) largest = std::min(largest, (current.durations[w] - groups_.minimum[w]) / -d[w]);
      const double mean = groups_.total(current.durations) / m;
      if (step < 0.0) step = 0.25 * mean / d.lpNorm<Eigen::Infinity>();  // first move: a quarter segment
      double trial_step = std::min(2.0 * step, largest);
      bool accepted = false;
      Point trial;
      for (int halving = 0; halving < 60 && trial_step > 0.0; ++halving, trial_step *= 0.5) {
        std::vector<double> T = current.durations;
        for (int w = 0; w < m; ++w) T[w] += trial_step * d[w];
        groups_.restore(T);
        trial = evaluate(std::move(T));
        if (trial.objective <= current.objective + 1e-4 * trial_step * slope) {
          accepted = true;
          break;
        }
      }
      if (!accepted) return converged(current, result);  // no decrease left at machine precision
      step = trial_step;
      if (accept(current, std::move(trial), result)) return converged(current, result, true);
    }
    return current;
  }

  // kLbfgs on the softmax/exp reparametrisation (see the header), Armijo backtracking.
  Point lbfgs(Point current, SegmentTimeResult& result) const {
    const SoftmaxChart chart(groups_, current.durations);
    if (chart.count() == 0) return converged(current, result);
    Eigen::VectorXd z = chart.start();
    Eigen::VectorXd gradient = chart.gradient(current.durations, current.gradient);
    LbfgsMemory memory;
    for (; result.iterations < options_.max_iterations; ++result.iterations) {
      Eigen::VectorXd direction = memory.direction(gradient);
      double slope = gradient.dot(direction);
      if (!(slope < 0.0)) {  // not a descent direction: restart from the gradient
        memory.clear();
        direction = -gradient / std::max(1.0, gradient.norm());
        slope = gradient.dot(direction);
        if (!(slope < 0.0)) return converged(current, result);
      }
      double step = 1.0;
      bool accepted = false;
      Point trial;
      for (int halving = 0; halving < 60; ++halving, step *= 0.5) {
        trial = evaluate(chart.durations(z + step * direction, current.durations));
        if (trial.objective <= current.objective + 1e-4 * step * slope) {
          accepted = true;
          break;
        }
      }
      if (!accepted) return converged(current, result);
      const Eigen::VectorXd trial_gradient = chart.gradient(trial.durations, trial.gradient);
      const Eigen::VectorXd s_k = step * direction;
      memory.update(s_k, trial_gradient - gradient);
      z += s_k;
      gradient = trial_gradient;
      if (accept(current, std::move(trial), result)) return converged(current, result, true);
    }
    return current;
  }

  // kNlopt: SLSQP (solvers/slsqp.h) with the group sums as equalities; the best point
  // evaluated wins. SLSQP starts from an identity Hessian, so it sees the problem scaled to
  // order one: durations in units of the mean duration, the objective in units of its
  // starting value.
  Point nlopt_slsqp(Point current, SegmentTimeResult& result) const {
    const int m = static_cast<int>(current.durations.size());
    const double time_unit = groups_.total(current.durations) / m;
    const double objective_unit = std::abs(current.objective) > 0.0 ? std::abs(current.objective) : 1.0;
    solvers::SlsqpProblem problem;
    problem.upper.assign(m, std::numeric_limits<double>::infinity());
    for (int w = 0; w < m; ++w) problem.lower.push_back(groups_.minimum[w] / time_unit);
    for (const auto& g : groups_.groups) {
      if (!g.fixed_sum) continue;
      if (g.end - g.begin == 1)
        problem.lower[g.begin] = problem.upper[g.begin] = current.durations[g.begin] / time_unit;
      else
        problem.sums.push_back({g.begin, g.end, g.sum / time_unit});
    }
    problem.objective = [&](const std::vector<double>& y, std::vector<double>& gradient) {
      std::vector<double> T(y.size());
      for (size_t w = 0; w < y.size(); ++w) T[w] = y[w] * time_unit;
      groups_.restore(T);  // SLSQP keeps linear equalities only up to rounding
      Point p = evaluate(std::move(T));
      for (size_t w = 0; w < gradient.size(); ++w)
        gradient[w] =
            p.value.ok() ? p.gradient[static_cast<Eigen::Index>(w)] * time_unit / objective_unit : 0.0;
      const double value = p.objective / objective_unit;
      if (p.objective < current.objective) {
        ++result.iterations;
        result.objective_history.push_back(p.objective);
        current = std::move(p);
      }
      return std::isfinite(value) ? value : std::numeric_limits<double>::max();  // a failed QP: never better
    };
    std::vector<double> y(m);
    for (int w = 0; w < m; ++w) y[w] = current.durations[w] / time_unit;
    result.converged =
        solvers::minimize_with_slsqp(problem, std::move(y),
                                     {.relative_tolerance = options_.relative_tolerance,
                                      .max_evaluations = 5 * std::max(1, options_.max_iterations)})
            .converged;
    return current;
  }

 private:
  // The thesis's forward differences: along g_i on fixed-sum groups (turned into the
  // projected gradient, P∇f = (m_g − 1)/m_g · (g_iᵀ∇f)_i), along e_i on free segments.
  Eigen::VectorXd differences(const Point& at) const {
    const int m = static_cast<int>(at.durations.size());
    Eigen::VectorXd estimate = Eigen::VectorXd::Zero(m);
    for (const auto& g : groups_.groups) {
      const int size = g.end - g.begin;
      if (g.fixed_sum && size == 1) continue;
      const double h = options_.finite_difference_step * g.sum / size;
      for (int i = g.begin; i < g.end; ++i) {
        std::vector<double> moved = at.durations;
        if (g.fixed_sum)
          for (int j = g.begin; j < g.end; ++j) moved[j] += h * (j == i ? 1.0 : -1.0 / (size - 1));
        else
          moved[i] += h;
        const double derivative = (evaluate(std::move(moved)).objective - at.objective) / h;
        estimate[i] = g.fixed_sum ? (size - 1.0) / size * derivative : derivative;
      }
    }
    return estimate;
  }

  // Takes an accepted iterate; true when the relative decrease fell below the tolerance.
  bool accept(Point& current, Point&& next, SegmentTimeResult& result) const {
    const double decrease = (current.objective - next.objective) / std::abs(current.objective);
    current = std::move(next);
    result.objective_history.push_back(current.objective);
    return decrease < options_.relative_tolerance;
  }
  static Point converged(Point& current, SegmentTimeResult& result, bool counted = false) {
    result.converged = true;
    if (counted) ++result.iterations;
    return std::move(current);
  }

  SegmentCostFunction& f_;
  const TimeGroups& groups_;
  const SegmentTimeOptions& options_;
};

}  // namespace

SegmentTimeOutcome optimize_segment_times(const Vehicle& vehicle, size_t index, const Basis& basis,
                                          const SegmentTimeOptions& options) {
  std::string why;
  if (!options.valid(&why)) throw std::invalid_argument("SegmentTimeOptions: " + why);
  const auto& keyframes = vehicle.keyframes;
  const bool free_end = options.time_penalty > 0.0 && !keyframes.back().time_fixed;
  const TimeGroups groups(keyframes, free_end, options.minimum_duration_fraction);
  SegmentCostFunction f(vehicle, index, basis, options.backend, options.refinement, options.yaw_weight);
  const Optimizer optimizer(f, groups, options);

  SegmentTimeOutcome outcome;
  SegmentTimeResult& result = outcome.result;
  result.method = options.method;
  result.time_penalty = options.time_penalty;
  result.yaw_weight = options.yaw_weight;
  result.minimum_durations = groups.minimum;
  for (size_t w = 0; w + 1 < keyframes.size(); ++w)
    result.initial_durations.push_back(keyframes[w + 1].time - keyframes[w].time);
  std::vector<double> start = result.initial_durations;
  groups.restore(start);  // a start below a minimum is moved in
  Point current = optimizer.evaluate(start);
  if (!current.value.ok()) {
    outcome.status = current.value.status;
    outcome.message = current.value.message + " (the initial segment times)";
    result.durations = result.initial_durations;
    result.solves = f.solves();
    return outcome;
  }
  result.initial_cost = current.value.cost;
  result.initial_objective = current.objective;
  result.objective_history.push_back(current.objective);
  switch (options.method) {
    case SegmentTimeMethod::kFiniteDifference:
    case SegmentTimeMethod::kGradient:
      current = optimizer.descend(std::move(current), result);
      break;
    case SegmentTimeMethod::kLbfgs:
      current = optimizer.lbfgs(std::move(current), result);
      break;
    case SegmentTimeMethod::kNlopt:
      current = optimizer.nlopt_slsqp(std::move(current), result);
      break;
  }
  result.durations = current.durations;
  result.cost = current.value.cost;
  result.objective = current.objective;
  result.solves = f.solves();
  outcome.status = PlanStatus::kOptimal;
  outcome.message = std::string("segment times optimised (") + to_string(options.method) + ", " +
                    std::to_string(result.solves) + " solves)";
  return outcome;
}

}  // namespace snapplan::planner
