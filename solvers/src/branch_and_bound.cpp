#include "snapplan/solvers/branch_and_bound.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <optional>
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

// Signed distance of x past alternative i of d, the largest over its half-spaces (≤ 0: it
// holds).
double violation(const Disjunction& d, int i, const Eigen::VectorXd& x) {
  double worst = -kInfinity;
  for (int r = i * d.rows_per_alternative; r < (i + 1) * d.rows_per_alternative; ++r) {
    const double norm = d.rows.row(r).norm();
    worst = std::max(worst, (d.rows.row(r).dot(x) - d.values[r]) / (norm > 0.0 ? norm : 1.0));
  }
  return worst;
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
    case SearchStatus::kNotRun:
      return "not_run";
    case SearchStatus::kOptimal:
      return "optimal";
    case SearchStatus::kFeasible:
      return "feasible";
    case SearchStatus::kInfeasible:
      return "infeasible";
    case SearchStatus::kNoSolution:
      return "no_solution";
    case SearchStatus::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

std::string DisjunctiveQp::invalid_reason() const {
  if (std::string reason = qp.invalid_reason(); !reason.empty()) return reason;
  for (size_t k = 0; k < disjunctions.size(); ++k) {
    const Disjunction& d = disjunctions[k];
    if (d.alternatives() == 0) return "disjunction " + std::to_string(k) + " has no alternative";
    if (!d.well_formed(qp.variables()))
      return "disjunction " + std::to_string(k) + " has the wrong dimensions";
    if (!d.rows.allFinite() || !d.values.allFinite())
      return "disjunction " + std::to_string(k) + " is not finite";
  }
  return {};
}

std::string_view to_string(SearchStop stop) {
  switch (stop) {
    case SearchStop::kNone:
      return "none";
    case SearchStop::kTimeLimit:
      return "time_limit";
    case SearchStop::kNodeLimit:
      return "node_limit";
    case SearchStop::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

namespace {

// One run of the search over one problem (the header's algorithm): the open nodes, the
// incumbent and the disjunctions known so far, with the steps as members — node selection,
// bounding, branching, incumbent update — so that solve() reads as the loop it is.
class Search {
 public:
  Search(const DisjunctiveQp& problem, const BranchAndBoundOptions& options)
      : options_(options),
        qp_(problem.qp),
        disjunctions_(problem.disjunctions),
        n_(problem.qp.variables()),
        start_(std::chrono::steady_clock::now()) {}

  BranchAndBoundResult run() {
    if (!solve_root()) return result_;
    if (options_.start.size() == n_) adopt_start();
    if (options_.root_heuristic && !disjunctions_.empty()) try_root_heuristic();
    open_.push_back({{}, root_.objective, root_.active_set, 0});
    if (options_.log)
      *options_.log << "    nodes     open       incumbent           bound        gap     time\n";
    while (!open_.empty()) {
      if (limit_reached()) break;
      std::optional<Node> node = select_node();
      if (!node) break;
      process(*node);
    }
    finish();
    return result_;
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double allowed_gap(double incumbent) const {
    return std::max(options_.absolute_gap, options_.relative_gap * std::abs(incumbent));
  }
  static bool later(const Node& a, const Node& b) {
    return a.bound > b.bound || (a.bound == b.bound && a.id > b.id);
  }

  // The convex part alone: infeasible there means infeasible everywhere.
  bool solve_root() {
    root_ = solver_.solve(qp_);
    result_.nodes = 1;
    result_.qp_iterations = root_.iterations;
    if (root_.optimal()) return true;
    const bool infeasible = root_.status == QpStatus::kInfeasible;
    result_.status = infeasible ? SearchStatus::kInfeasible : SearchStatus::kNumericalFailure;
    result_.message = infeasible ? "the convex constraints alone are infeasible: " + root_.message
                                 : "root QP: " + root_.brief();
    result_.time_s = elapsed();
    return false;
  }

  // Node rows: the fixed alternatives' half-spaces, stacked in order of fixing (a child's
  // rows extend its parent's, so the parent's active set indices stay valid).
  void node_rows(const std::vector<std::pair<int, int>>& fixed, Eigen::MatrixXd& rows,
                 Eigen::VectorXd& values) const {
    Eigen::Index count = 0;
    for (const auto& [k, alternative] : fixed) count += disjunctions_[k].rows_per_alternative;
    rows.resize(count, n_);
    values.resize(count);
    Eigen::Index r = 0;
    for (const auto& [k, alternative] : fixed) {
      const Disjunction& d = disjunctions_[k];
      const int first = alternative * d.rows_per_alternative;
      rows.middleRows(r, d.rows_per_alternative) = d.rows.middleRows(first, d.rows_per_alternative);
      values.segment(r, d.rows_per_alternative) = d.values.segment(first, d.rows_per_alternative);
      r += d.rows_per_alternative;
    }
  }

  // min(incumbent, the open nodes' bounds, failed nodes' bounds): a valid lower bound.
  double current_bound() const {
    double bound = std::min(result_.objective, failed_bound_);
    if (best_first_ && !open_.empty()) return std::min(bound, open_.front().bound);
    for (const Node& node : open_) bound = std::min(bound, node.bound);
    return bound;
  }

  // Lazy disjunctions the solution violates join the problem; true when there were any.
  bool separated(const Eigen::VectorXd& solution) {
    if (!options_.separate) return false;
    std::vector<Disjunction> more = options_.separate(solution);
    for (Disjunction& d : more) {
      if (!d.well_formed(n_))
        throw std::invalid_argument("BranchAndBound: a separated disjunction is malformed");
      disjunctions_.push_back(std::move(d));
    }
    result_.separations += !more.empty();
    return !more.empty();
  }

  // A solution that satisfies every disjunction: the new incumbent when it is better.
  void offer(const QpResult& qp, std::vector<int> choices) {
    if (!(qp.objective < result_.objective)) return;
    result_.primal = qp.primal;
    result_.objective = qp.objective;
    result_.choices = std::move(choices);
    ++result_.incumbents;
    result_.time_to_optimal_s = elapsed();
    if (result_.time_to_first_s < 0.0) result_.time_to_first_s = result_.time_to_optimal_s;
    if (options_.on_incumbent)
      options_.on_incumbent({result_.primal, result_.objective, result_.choices, result_.nodes,
                             result_.time_to_optimal_s, std::min(current_bound(), result_.objective)});
  }

  // BranchAndBoundOptions::start, when it meets every disjunction, as the first incumbent.
  void adopt_start() {
    const Eigen::VectorXd& x = options_.start;
    std::vector<int> choices;
    for (const Disjunction& d : disjunctions_) {
      const auto [alternative, v] = nearest_alternative(d, x);
      if (v > options_.feasibility_tolerance) return;
      choices.push_back(alternative);
    }
    if (separated(x)) return;
    result_.primal = x;
    result_.objective = 0.5 * x.dot(qp_.hessian * x) + qp_.linear_cost.dot(x);
    result_.choices = std::move(choices);
    result_.time_to_first_s = result_.time_to_optimal_s = elapsed();
  }

  // Every disjunction's least-violated alternative at the root optimum, as one QP.
  void try_root_heuristic() {
    std::vector<std::pair<int, int>> fixed;
    for (size_t k = 0; k < disjunctions_.size(); ++k)
      fixed.emplace_back(static_cast<int>(k), nearest_alternative(disjunctions_[k], root_.primal).first);
    Eigen::MatrixXd rows;
    Eigen::VectorXd values;
    node_rows(fixed, rows, values);
    const QpResult guess = solver_.solve_with(rows, values, root_.active_set);
    ++result_.nodes;
    result_.qp_iterations += guess.iterations;
    if (guess.optimal() && !separated(guess.primal)) {
      std::vector<int> choices;
      for (const auto& [k, alternative] : fixed) choices.push_back(alternative);
      offer(guess, std::move(choices));
    }
  }

  bool limit_reached() {
    if (options_.interrupted && options_.interrupted())
      result_.stopped_by = SearchStop::kInterrupted;
    else if (result_.nodes >= options_.node_limit)
      result_.stopped_by = SearchStop::kNodeLimit;
    else if (elapsed() > options_.time_limit_s)
      result_.stopped_by = SearchStop::kTimeLimit;
    return result_.stopped_by != SearchStop::kNone;
  }

  // Node selection: depth first until an incumbent exists, then best bound (ties: the
  // older node). nullopt when the best open bound cannot improve on the incumbent: the
  // search has closed.
  std::optional<Node> select_node() {
    while (!open_.empty()) {
      if (!best_first_ && std::isfinite(result_.objective)) {
        best_first_ = true;
        std::make_heap(open_.begin(), open_.end(), later);
      }
      if (best_first_) std::pop_heap(open_.begin(), open_.end(), later);
      Node node = std::move(open_.back());
      open_.pop_back();
      // (Written as a negation: without an incumbent the threshold is inf − inf = NaN, and
      // no node may be pruned then.)
      if (!(node.bound >= result_.objective - allowed_gap(result_.objective))) return node;
      if (best_first_) {  // the smallest bound cannot improve on the incumbent: none can
        open_.clear();
        return std::nullopt;
      }
      if (limit_reached()) return std::nullopt;
    }
    return std::nullopt;
  }

  // Bounding: the node's QP from its parent's active set, stopped at the incumbent's
  // objective limit; then branching or a new incumbent.
  void process(const Node& node) {
    Eigen::MatrixXd rows;
    Eigen::VectorXd values;
    node_rows(node.fixed, rows, values);
    solver_.set_objective_limit(
        std::isfinite(result_.objective) ? result_.objective - allowed_gap(result_.objective) : kInfinity);
    const QpResult qp =
        solver_.solve_with(rows, values, options_.warm_start ? node.parent_active : std::vector<int>{});
    ++result_.nodes;
    result_.qp_iterations += qp.iterations;
    if (elapsed() >= next_log_) {
      log_line("");
      next_log_ = elapsed() + options_.log_interval_s;
    }
    if (qp.status == QpStatus::kObjectiveLimit) {
      ++result_.pruned_by_limit;
      return;
    }
    if (qp.status == QpStatus::kInfeasible) return;
    if (!qp.optimal()) {
      ++result_.failed_nodes;
      failed_bound_ = std::min(failed_bound_, node.bound);
      return;
    }
    if (qp.objective >= result_.objective - allowed_gap(result_.objective)) return;
    std::vector<int> choices;
    const int branch = branching_disjunction(node, qp.primal, choices);
    if (branch < 0) {
      offer(qp, std::move(choices));
      log_line("*");
      return;
    }
    push_children(node, qp, branch);
  }

  // Branching: the most (or first) violated disjunction the node has not fixed, or −1 when
  // the solution satisfies all, counting the lazily separated ones; `choices` gets an
  // alternative per disjunction (the nearest one where it is not fixed).
  int branching_disjunction(const Node& node, const Eigen::VectorXd& x, std::vector<int>& choices) {
    std::vector<char> is_fixed(disjunctions_.size(), 0);
    for (const auto& [k, alternative] : node.fixed) is_fixed[k] = 1;
    int branch = -1;
    double worst = options_.feasibility_tolerance;
    choices.assign(disjunctions_.size(), 0);
    for (const auto& [k, alternative] : node.fixed) choices[k] = alternative;
    auto choose = [&](size_t from) {
      for (size_t k = from; k < disjunctions_.size(); ++k) {
        if (k < is_fixed.size() && is_fixed[k]) continue;
        const auto [alternative, v] = nearest_alternative(disjunctions_[k], x);
        choices[k] = alternative;
        if (v > worst) {
          worst = v;
          branch = static_cast<int>(k);
          if (options_.branching == BranchingRule::kFirstViolated) break;
        }
      }
    };
    choose(0);
    if (const size_t known = disjunctions_.size(); branch < 0 && separated(x)) {
      choices.resize(disjunctions_.size(), 0);
      choose(known);  // branch on the new ones
    }
    return branch;
  }

  // A child per alternative, the least violated last so that depth first takes it next.
  void push_children(const Node& node, const QpResult& qp, int branch) {
    const Disjunction& d = disjunctions_[branch];
    std::vector<int> order(d.alternatives());
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> distance(d.alternatives());
    for (int i = 0; i < d.alternatives(); ++i) distance[i] = violation(d, i, qp.primal);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return distance[a] > distance[b]; });
    for (int alternative : order) {
      Node child{node.fixed, qp.objective, qp.active_set, next_id_++};
      child.fixed.emplace_back(branch, alternative);
      open_.push_back(std::move(child));
      if (best_first_) std::push_heap(open_.begin(), open_.end(), later);
    }
  }

  // Status, bound, gap and message once the loop has ended.
  void finish() {
    const bool stopped = result_.stopped_by != SearchStop::kNone;
    const bool interrupted = result_.stopped_by == SearchStop::kInterrupted;
    result_.disjunctions = static_cast<int>(disjunctions_.size());
    result_.bound = stopped ? current_bound() : std::min(result_.objective, failed_bound_);
    result_.time_s = elapsed();
    if (!std::isfinite(result_.objective)) {
      const bool proved = !stopped && result_.failed_nodes == 0;
      result_.status = proved ? SearchStatus::kInfeasible : SearchStatus::kNoSolution;
      result_.message = proved    ? "no point meets the constraints and every disjunction"
                        : stopped ? std::string(interrupted ? "interrupted" : "a limit stopped the search") +
                                        " before any point met every disjunction"
                                  : "no incumbent found, but node QPs failed: infeasibility is not proved";
      if (proved) result_.bound = kInfinity;
    } else {
      result_.gap = (result_.objective - result_.bound) / std::max(std::abs(result_.objective), 1e-10);
      result_.status = result_.objective - result_.bound > allowed_gap(result_.objective)
                           ? SearchStatus::kFeasible
                           : SearchStatus::kOptimal;
      result_.message = result_.status == SearchStatus::kOptimal ? "optimal within the gap tolerances"
                        : interrupted                            ? "interrupted: the incumbent and its gap"
                                      : "a limit stopped the search: the incumbent and its gap";
    }
    if (result_.failed_nodes > 0)
      result_.message += "; " + std::to_string(result_.failed_nodes) +
                         " node QP(s) failed numerically: their parents' bounds stay in the bound";
    log_line("done");
  }

  // A progress line, MIP-solver style.
  void log_line(const char* event) const {
    if (!options_.log) return;
    const double bound = current_bound();
    *options_.log << std::setw(9) << result_.nodes << std::setw(9) << open_.size() << std::setw(16)
                  << std::setprecision(9) << result_.objective << std::setw(16) << bound << std::setw(11)
                  << std::setprecision(3)
                  << (std::isfinite(result_.objective)
                          ? 100.0 * (result_.objective - bound) / std::max(std::abs(result_.objective), 1e-10)
                          : kInfinity)
                  << "%" << std::setw(9) << std::setprecision(3) << elapsed() << "s " << event << "\n";
  }

  const BranchAndBoundOptions& options_;
  const DenseQp& qp_;
  std::vector<Disjunction> disjunctions_;  // grows with `separate`
  const int n_;
  const std::chrono::steady_clock::time_point start_;
  BranchAndBoundResult result_;
  DualActiveSetQp solver_;
  QpResult root_;
  std::vector<Node> open_;  // a stack while diving (no incumbent yet), then a heap on (bound, id)
  bool best_first_ = false;
  double failed_bound_ = kInfinity;  // nodes whose QP failed still bound the optimum
  long next_id_ = 1;
  double next_log_ = options_.log ? 0.0 : kInfinity;
};

}  // namespace

BranchAndBound::BranchAndBound(BranchAndBoundOptions options) : options_(std::move(options)) {}

BranchAndBoundResult BranchAndBound::solve(const DisjunctiveQp& problem) {
  if (const std::string reason = problem.invalid_reason(); !reason.empty())
    throw std::invalid_argument("BranchAndBound: " + reason);
  return Search(problem, options_).run();
}

}  // namespace snapplan::solvers
