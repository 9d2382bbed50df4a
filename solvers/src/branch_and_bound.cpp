#include "snapplan/solvers/branch_and_bound.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace snapplan::solvers {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Node {
  std::vector<std::pair<int, int>> fixed;  // (disjunction, alternative), in order of fixing
  double bound = -kInfinity;               // the parent's objective: a lower bound for this node
  std::vector<int> parent_active;          // the parent's active set (indices stay valid)
  long id = 0;
};

// Signed distance of x past alternative i of d (≤ 0: it holds).
double violation(const Disjunction& d, int i, const Eigen::VectorXd& x) {
  const double norm = d.rows.row(i).norm();
  return (d.rows.row(i).dot(x) - d.values[i]) / (norm > 0.0 ? norm : 1.0);
}

// The least-violated alternative of d at x, and its violation.
std::pair<int, double> nearest_alternative(const Disjunction& d, const Eigen::VectorXd& x) {
  int best = 0;
  double smallest = kInfinity;
  for (int i = 0; i < d.alternatives(); ++i)
    if (const double v = violation(d, i, x); v < smallest) smallest = v, best = i;
  return {best, smallest};
}

}  // namespace

std::string_view to_string(SearchStatus status) {
  switch (status) {
    case SearchStatus::kNotRun: return "not_run";
    case SearchStatus::kOptimal: return "optimal";
    case SearchStatus::kFeasible: return "feasible";
    case SearchStatus::kInfeasible: return "infeasible";
    case SearchStatus::kNoSolution: return "no_solution";
    case SearchStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

std::string DisjunctiveQp::invalid_reason() const {
  if (std::string reason = qp.invalid_reason(); !reason.empty()) return reason;
  for (size_t k = 0; k < disjunctions.size(); ++k) {
    const Disjunction& d = disjunctions[k];
    if (d.alternatives() == 0) return "disjunction " + std::to_string(k) + " has no alternative";
    if (d.rows.cols() != qp.variables() || d.values.size() != d.rows.rows())
      return "disjunction " + std::to_string(k) + " has the wrong dimensions";
    if (!d.rows.allFinite() || !d.values.allFinite()) return "disjunction " + std::to_string(k) + " is not finite";
  }
  return {};
}

BranchAndBound::BranchAndBound(BranchAndBoundOptions options) : options_(std::move(options)) {}

BranchAndBoundResult BranchAndBound::solve(const DisjunctiveQp& problem) {
  if (const std::string reason = problem.invalid_reason(); !reason.empty())
    throw std::invalid_argument("BranchAndBound: " + reason);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::vector<Disjunction> disjunctions = problem.disjunctions;  // grows with `separate`
  const int n = problem.qp.variables();
  BranchAndBoundResult result;

  DualActiveSetQp solver;
  const QpResult root = solver.solve(problem.qp);
  result.nodes = 1;
  result.qp_iterations = root.iterations;
  if (root.status == QpStatus::kInfeasible) {
    result.status = SearchStatus::kInfeasible;
    result.message = "the convex constraints alone are infeasible: " + root.message;
    result.time_s = elapsed();
    return result;
  }
  if (!root.optimal()) {
    result.status = SearchStatus::kNumericalFailure;
    result.message = "root QP: " + root.brief();
    result.time_s = elapsed();
    return result;
  }

  // Node rows: the fixed alternatives, stacked in order of fixing.
  auto node_rows = [&](const std::vector<std::pair<int, int>>& fixed, Eigen::MatrixXd& rows, Eigen::VectorXd& values) {
    rows.resize(static_cast<Eigen::Index>(fixed.size()), n);
    values.resize(static_cast<Eigen::Index>(fixed.size()));
    for (size_t r = 0; r < fixed.size(); ++r) {
      rows.row(r) = disjunctions[fixed[r].first].rows.row(fixed[r].second);
      values[r] = disjunctions[fixed[r].first].values[fixed[r].second];
    }
  };
  auto allowed_gap = [&](double incumbent) {
    return std::max(options_.absolute_gap, options_.relative_gap * std::abs(incumbent));
  };
  // Open nodes: a stack while diving (no incumbent yet), then a heap on (bound, id).
  std::vector<Node> open;
  bool best_first = false;
  const auto later = [](const Node& a, const Node& b) { return a.bound > b.bound || (a.bound == b.bound && a.id > b.id); };
  double failed_bound = kInfinity;  // nodes whose QP failed still bound the optimum
  auto current_bound = [&] {
    double bound = std::min(result.objective, failed_bound);
    if (best_first && !open.empty()) return std::min(bound, open.front().bound);
    for (const Node& node : open) bound = std::min(bound, node.bound);
    return bound;
  };
  // Lazy disjunctions the solution violates join the problem; true when there were any.
  auto separated = [&](const Eigen::VectorXd& solution) {
    if (!options_.separate) return false;
    std::vector<Disjunction> more = options_.separate(solution);
    for (Disjunction& d : more) {
      if (d.alternatives() == 0 || d.rows.cols() != n || d.values.size() != d.rows.rows())
        throw std::invalid_argument("BranchAndBound: a separated disjunction is malformed");
      disjunctions.push_back(std::move(d));
    }
    result.separations += !more.empty();
    return !more.empty();
  };
  // A node's solution: satisfies every disjunction (→ incumbent) or names the one to branch on.
  auto offer = [&](const QpResult& qp, std::vector<int> choices) {
    if (!(qp.objective < result.objective)) return;
    result.primal = qp.primal;
    result.objective = qp.objective;
    result.choices = std::move(choices);
    ++result.incumbents;
    result.time_to_optimal_s = elapsed();
    if (result.time_to_first_s < 0.0) result.time_to_first_s = result.time_to_optimal_s;
    if (options_.on_incumbent)
      options_.on_incumbent({result.primal, result.objective, result.choices, result.nodes, result.time_to_optimal_s,
                             std::min(current_bound(), result.objective)});
  };

  if (options_.root_heuristic && !disjunctions.empty()) {
    std::vector<std::pair<int, int>> fixed;
    for (size_t k = 0; k < disjunctions.size(); ++k)
      fixed.emplace_back(static_cast<int>(k), nearest_alternative(disjunctions[k], root.primal).first);
    Eigen::MatrixXd rows;
    Eigen::VectorXd values;
    node_rows(fixed, rows, values);
    const QpResult guess = solver.solve_with(rows, values, root.active_set);
    ++result.nodes;
    result.qp_iterations += guess.iterations;
    if (guess.optimal() && !separated(guess.primal)) {
      std::vector<int> choices;
      for (const auto& [k, alternative] : fixed) choices.push_back(alternative);
      offer(guess, std::move(choices));
    }
  }
  open.push_back({{}, root.objective, root.active_set, 0});
  long next_id = 1;
  double next_log = options_.log ? 0.0 : kInfinity;
  auto log_line = [&](const char* event) {
    if (!options_.log) return;
    const double bound = current_bound();
    *options_.log << std::setw(9) << result.nodes << std::setw(9) << open.size() << std::setw(16)
                  << std::setprecision(9) << result.objective << std::setw(16) << bound << std::setw(11)
                  << std::setprecision(3)
                  << (std::isfinite(result.objective) ? 100.0 * (result.objective - bound) /
                                                           std::max(std::abs(result.objective), 1e-10)
                                                     : kInfinity)
                  << "%" << std::setw(9) << std::setprecision(3) << elapsed() << "s " << event << "\n";
  };
  if (options_.log) *options_.log << "    nodes     open       incumbent           bound        gap     time\n";

  bool stopped = false;
  while (!open.empty()) {
    result.interrupted = options_.interrupted && options_.interrupted();
    if (result.interrupted || result.nodes >= options_.node_limit || elapsed() > options_.time_limit_s) {
      stopped = true;
      break;
    }
    // Depth first until an incumbent exists, then best bound (ties: the older node).
    if (!best_first && std::isfinite(result.objective)) {
      best_first = true;
      std::make_heap(open.begin(), open.end(), later);
    }
    if (best_first) std::pop_heap(open.begin(), open.end(), later);
    Node node = std::move(open.back());
    open.pop_back();
    if (node.bound >= result.objective - allowed_gap(result.objective)) {
      if (best_first) {  // the smallest bound cannot improve on the incumbent: none can
        open.clear();
        break;
      }
      continue;
    }

    Eigen::MatrixXd rows;
    Eigen::VectorXd values;
    node_rows(node.fixed, rows, values);
    solver.set_objective_limit(std::isfinite(result.objective) ? result.objective - allowed_gap(result.objective)
                                                               : kInfinity);
    const QpResult qp = solver.solve_with(rows, values, options_.warm_start ? node.parent_active : std::vector<int>{});
    ++result.nodes;
    result.qp_iterations += qp.iterations;
    if (elapsed() >= next_log) {
      log_line("");
      next_log = elapsed() + options_.log_interval_s;
    }
    if (qp.status == QpStatus::kObjectiveLimit) {
      ++result.pruned_by_limit;
      continue;
    }
    if (qp.status == QpStatus::kInfeasible) continue;
    if (!qp.optimal()) {
      ++result.failed_nodes;
      failed_bound = std::min(failed_bound, node.bound);
      continue;
    }
    if (qp.objective >= result.objective - allowed_gap(result.objective)) continue;

    // Branching: the most (or first) violated disjunction not yet fixed.
    std::vector<char> is_fixed(disjunctions.size(), 0);
    for (const auto& [k, alternative] : node.fixed) is_fixed[k] = 1;
    int branch = -1;
    double worst = options_.feasibility_tolerance;
    std::vector<int> choices(disjunctions.size(), 0);
    for (const auto& [k, alternative] : node.fixed) choices[k] = alternative;
    auto choose = [&](size_t from) {
      for (size_t k = from; k < disjunctions.size(); ++k) {
        if (k < is_fixed.size() && is_fixed[k]) continue;
        const auto [alternative, v] = nearest_alternative(disjunctions[k], qp.primal);
        choices[k] = alternative;
        if (v > worst) {
          worst = v;
          branch = static_cast<int>(k);
          if (options_.branching == BranchingRule::kFirstViolated) break;
        }
      }
    };
    choose(0);
    if (const size_t known = disjunctions.size(); branch < 0 && separated(qp.primal)) {
      choices.resize(disjunctions.size(), 0);
      choose(known);  // branch on the new ones
    }
    if (branch < 0) {
      offer(qp, std::move(choices));
      log_line("*");
      continue;
    }
    // Children, the least violated alternative last so that depth first takes it next.
    const Disjunction& d = disjunctions[branch];
    std::vector<int> order(d.alternatives());
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> distance(d.alternatives());
    for (int i = 0; i < d.alternatives(); ++i) distance[i] = violation(d, i, qp.primal);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return distance[a] > distance[b]; });
    for (int alternative : order) {
      Node child{node.fixed, qp.objective, qp.active_set, next_id++};
      child.fixed.emplace_back(branch, alternative);
      open.push_back(std::move(child));
      if (best_first) std::push_heap(open.begin(), open.end(), later);
    }
  }

  result.disjunctions = static_cast<int>(disjunctions.size());
  result.bound = stopped ? current_bound() : std::min(result.objective, failed_bound);
  result.time_s = elapsed();
  if (!std::isfinite(result.objective)) {
    const bool proved = !stopped && result.failed_nodes == 0;
    result.status = proved ? SearchStatus::kInfeasible : SearchStatus::kNoSolution;
    result.message = proved    ? "no point meets the constraints and every disjunction"
                     : stopped ? std::string(result.interrupted ? "interrupted" : "a limit stopped the search") +
                                     " before any point met every disjunction"
                               : "no incumbent found, but node QPs failed: infeasibility is not proved";
    if (proved) result.bound = kInfinity;
  } else {
    result.gap = (result.objective - result.bound) / std::max(std::abs(result.objective), 1e-10);
    result.status = result.objective - result.bound > allowed_gap(result.objective) ? SearchStatus::kFeasible
                                                                                   : SearchStatus::kOptimal;
    result.message = result.status == SearchStatus::kOptimal ? "optimal within the gap tolerances"
                     : result.interrupted ? "interrupted: the incumbent and its gap"
                                          : "a limit stopped the search: the incumbent and its gap";
  }
  if (result.failed_nodes > 0)
    result.message += "; " + std::to_string(result.failed_nodes) +
                      " node QP(s) failed numerically: their parents' bounds stay in the bound";
  log_line("done");
  return result;
}

}  // namespace snapplan::solvers
