#pragma once
// Branch and bound for a convex QP with disjunctions — "at least one of these half-spaces
// holds" — the mixed-integer QP of obstacle avoidance (thesis §7.2.3) without its integers.
//
// Formulation. The thesis writes each disjunction with binaries and big-M (7.5). We branch
// on the disjunction itself: a node fixes, for some disjunctions, which alternative holds,
// and its QP is the convex part plus those half-spaces. Why: a big-M relaxation is weak (at
// the root every face constraint is relaxed by M and the bound is the obstacle-free cost
// anyway), M must be chosen, and a binary branch "b = 0" fixes one face while "b = 1" fixes
// nothing; one child per alternative partitions the feasible set exactly, every node QP is
// an ordinary QP with no M, and children only add rows to their parent.
//
// Node QPs are solved by DualActiveSetQp::solve_with from the parent's active set: a child
// adds one row, which a dual method accepts from the parent's optimum (dual feasible) —
// typically a few active-set changes. Every node QP carries the incumbent as an objective
// limit, so it stops as soon as its lower bound shows the node cannot improve.
//
// Lazy disjunctions: a problem may start with some of its disjunctions only; `separate` is
// shown each node solution that satisfies every disjunction known so far and returns those it
// violates that the search does not have yet. They join the problem for every node (node
// bounds stay valid: each node's QP is a relaxation), and the node branches on them; a
// solution `separate` finds nothing against is an incumbent. One tree, no restarts.
//
// Search: depth-first (most promising alternative first) until the first incumbent, then
// best-bound to close the gap. Branching on the most violated disjunction (largest
// distance to its nearest alternative) or the first violated one. Incumbent heuristic at the
// root: every disjunction's least-violated alternative at the root optimum, solved as one QP.
// At every moment the bound is min(incumbent, the open nodes' bounds) — a valid lower bound —
// and the search is deterministic (ties broken by node number).
#include "snapplan/solvers/dual_active_set_qp.h"

#include <Eigen/Dense>

#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::solvers {

// Alternative i is the intersection of `rows_per_alternative` half-spaces, rows
// i·k … i·k + k − 1 of `rows` x ≤ `values` (k = 1: one half-space per alternative, as in
// the thesis's (7.5); more: e.g. one face held at several times).
struct Disjunction {
  Eigen::MatrixXd rows;
  Eigen::VectorXd values;
  int rows_per_alternative = 1;
  int alternatives() const {
    return rows_per_alternative > 0 ? static_cast<int>(rows.rows()) / rows_per_alternative : 0;
  }
  bool well_formed(Eigen::Index variables) const {
    return rows_per_alternative > 0 && alternatives() > 0 && rows.rows() % rows_per_alternative == 0 &&
           rows.cols() == variables && values.size() == rows.rows();
  }
};

struct DisjunctiveQp {
  DenseQp qp;
  std::vector<Disjunction> disjunctions;
  std::string invalid_reason() const;  // empty when well formed
};

// Enum values travel (plan files, DDS): they only grow at the end.
enum class SearchStatus {
  kNotRun,
  kOptimal,           // the incumbent is optimal within the gap tolerances
  kFeasible,          // a limit stopped the search: the incumbent and its gap
  kInfeasible,        // no point satisfies the constraints and every disjunction
  kNoSolution,        // a limit stopped the search before any incumbent
  kNumericalFailure,  // the root QP failed
};
std::string_view to_string(SearchStatus status);

// Why a search ended before closing its gap (kNone: it closed, or proved infeasibility).
enum class SearchStop { kNone, kTimeLimit, kNodeLimit, kInterrupted };
std::string_view to_string(SearchStop stop);  // "none", "time_limit", "node_limit", "interrupted"

enum class BranchingRule { kMostViolated, kFirstViolated };

struct Incumbent {
  Eigen::VectorXd primal;
  double objective = 0.0;
  std::vector<int> choices;  // per disjunction: an alternative that holds at primal
  long nodes = 0;            // when it was found
  double time_s = 0.0;
  double bound = 0.0;  // the lower bound at that moment
};

struct BranchAndBoundOptions {
  double time_limit_s = std::numeric_limits<double>::infinity();
  long node_limit = 1000000;
  double relative_gap = 1e-9;  // stop when incumbent − bound ≤ max(absolute, relative·|incumbent|)
  double absolute_gap = 1e-9;
  BranchingRule branching = BranchingRule::kMostViolated;
  bool warm_start = true;  // node QPs from the parent's active set (false: from scratch)
  bool root_heuristic = true;
  // An alternative holds when (a x − b) / ‖a‖ ≤ this.
  double feasibility_tolerance = 1e-9;
  std::function<void(const Incumbent&)> on_incumbent = nullptr;  // each new, better incumbent
  // Polled before each node: true stops the search as a limit does (the incumbent and its
  // gap), e.g. for a cancelled request.
  std::function<bool()> interrupted = nullptr;
  // Lazy disjunctions (see the top): those the solution violates and the search lacks.
  std::function<std::vector<Disjunction>(const Eigen::VectorXd& solution)> separate = nullptr;
  // A point the caller knows meets the convex constraints (e.g. the optimum of a tighter
  // restriction of the same problem): when it also meets every disjunction — those given and
  // those `separate` finds — it is the first incumbent, so nodes that cannot improve on it are
  // pruned from the start. It is not passed to on_incumbent (the caller has it). Empty: none.
  Eigen::VectorXd start = Eigen::VectorXd();
  std::ostream* log = nullptr;  // progress lines, MIP-solver style
  double log_interval_s = 1.0;
};

struct BranchAndBoundResult {
  SearchStatus status = SearchStatus::kNotRun;
  std::string message;
  Eigen::VectorXd primal;
  double objective = std::numeric_limits<double>::infinity();
  double bound = -std::numeric_limits<double>::infinity();  // valid lower bound on the optimum
  double gap = std::numeric_limits<double>::infinity();     // (objective − bound) / max(|objective|, 1e-10)
  std::vector<int> choices;
  long nodes = 0;            // node QPs solved (the root included)
  long qp_iterations = 0;    // active-set changes over all node QPs
  long pruned_by_limit = 0;  // node QPs stopped early by the incumbent's objective limit
  long failed_nodes = 0;     // node QPs that failed numerically (pruned, counted here)
  int incumbents = 0;
  double time_to_first_s = -1.0;    // T1: the first incumbent
  double time_to_optimal_s = -1.0;  // the last incumbent (optimal when the search closed)
  double time_s = 0.0;
  SearchStop stopped_by = SearchStop::kNone;  // the limit that ended the search, if any
  int separations = 0;                        // calls of `separate` that added disjunctions
  int disjunctions = 0;                       // the problem's, and those added

  bool has_solution() const { return status == SearchStatus::kOptimal || status == SearchStatus::kFeasible; }
};

class BranchAndBound {
 public:
  explicit BranchAndBound(BranchAndBoundOptions options = {});
  // Throws std::invalid_argument when problem.invalid_reason() is not empty.
  BranchAndBoundResult solve(const DisjunctiveQp& problem);

 private:
  BranchAndBoundOptions options_;
};

}  // namespace snapplan::solvers
