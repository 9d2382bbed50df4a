// Our branch and bound (solvers/branch_and_bound.h) against exhaustive enumeration of every
// assignment of alternatives — each a convex QP solved on its own — on seeded random
// problems; the bound never passes the incumbent; the reported choices re-solve to the same
// cost; limits, infeasibility, callbacks and the warm start.
#include "qp_examples.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

namespace snapplan::solvers {
namespace {

using testing::random_matrix;

// A strictly convex QP in n variables (a random positive definite Hessian, a linear cost
// pulling the minimum off-centre, a few random feasible inequalities) and `count`
// disjunctions of 2–4 alternatives, each a half-space that cuts off the unconstrained
// optimum by 0.05–0.55: "leave the region around it", so every disjunction binds there.
DisjunctiveQp random_problem(int n, int count, std::mt19937& rng) {
  DisjunctiveQp problem;
  problem.qp = testing::random_feasible_qp(n, 1, 3, 0, rng);
  const Eigen::VectorXd root = DualActiveSetQp().solve(problem.qp).primal;
  std::uniform_int_distribution<int> alternatives(2, 4);
  for (int k = 0; k < count; ++k) {
    Disjunction d;
    const int m = alternatives(rng);
    d.rows = random_matrix(m, n, rng);
    d.values = d.rows * root - Eigen::VectorXd(random_matrix(m, 1, rng).array().abs() * 0.5 + 0.05);
    problem.disjunctions.push_back(std::move(d));
  }
  return problem;
}

// min over every assignment (one alternative per disjunction) of the QP with those rows.
double enumerate(const DisjunctiveQp& problem) {
  const size_t count = problem.disjunctions.size();
  std::vector<int> choice(count, 0);
  double best = INFINITY;
  for (;;) {
    DenseQp qp = problem.qp;
    const Eigen::Index base = qp.inequality_matrix.rows();
    qp.inequality_matrix.conservativeResize(base + static_cast<Eigen::Index>(count), Eigen::NoChange);
    qp.inequality_values.conservativeResize(base + static_cast<Eigen::Index>(count));
    for (size_t k = 0; k < count; ++k) {
      qp.inequality_matrix.row(base + k) = problem.disjunctions[k].rows.row(choice[k]);
      qp.inequality_values[base + k] = problem.disjunctions[k].values[choice[k]];
    }
    const QpResult r = DualActiveSetQp().solve(qp);
    if (r.optimal()) best = std::min(best, r.objective);
    size_t k = 0;
    while (k < count && ++choice[k] == problem.disjunctions[k].alternatives()) choice[k++] = 0;
    if (k == count) return best;
  }
}

// The QP with the result's choices fixed: its optimum must be the reported objective.
double resolve_choices(const DisjunctiveQp& problem, const std::vector<int>& choices) {
  DenseQp qp = problem.qp;
  const Eigen::Index base = qp.inequality_matrix.rows(), count = static_cast<Eigen::Index>(choices.size());
  qp.inequality_matrix.conservativeResize(base + count, Eigen::NoChange);
  qp.inequality_values.conservativeResize(base + count);
  for (Eigen::Index k = 0; k < count; ++k) {
    qp.inequality_matrix.row(base + k) = problem.disjunctions[k].rows.row(choices[k]);
    qp.inequality_values[base + k] = problem.disjunctions[k].values[choices[k]];
  }
  const QpResult r = DualActiveSetQp().solve(qp);
  EXPECT_TRUE(r.optimal()) << r.brief();
  return r.objective;
}

// The result against the enumerated optimum: infeasible when it is infinite, else optimal
// with its objective (1e-8 relative: both are exact QP optima; 1e-8 covers the QP
// tolerances) and a bound below it. True when there is a solution to check further.
bool matches_reference(const BranchAndBoundResult& result, double reference, int trial) {
  if (!std::isfinite(reference)) {
    EXPECT_EQ(result.status, SearchStatus::kInfeasible) << trial;
    return false;
  }
  EXPECT_EQ(result.status, SearchStatus::kOptimal) << trial << ": " << result.message;
  EXPECT_NEAR(result.objective, reference, 1e-8 * (1.0 + std::abs(reference))) << trial;
  EXPECT_LE(result.bound, result.objective);
  return result.status == SearchStatus::kOptimal;
}

// The 200 seeded problems of the tests below (4–8 variables, 1–5 disjunctions), each with its
// enumerated optimum.
template <class Check>
void for_each_seeded_problem(const Check& check) {
  std::mt19937 rng(2026);
  for (int trial = 0; trial < 200; ++trial) {
    const DisjunctiveQp problem = random_problem(4 + trial % 5, 1 + trial % 5, rng);
    check(trial, problem, enumerate(problem));
  }
}

// 200 seeded problems, 4–8 variables, 1–5 disjunctions: the optimum equals enumeration's
// to 1e-8 relative (both are exact QP optima; 1e-8 covers the QP tolerances), with both
// branching rules and with and without warm starts; infeasible exactly when enumeration
// finds nothing.
TEST(BranchAndBound, MatchesExhaustiveEnumeration) {
  int feasible = 0, binding = 0;
  for_each_seeded_problem([&](int trial, const DisjunctiveQp& problem, double reference) {
    const double unconstrained = DualActiveSetQp().solve(problem.qp).objective;
    binding += reference > unconstrained + 1e-6 * (1 + std::abs(unconstrained));
    for (const BranchAndBoundOptions& options :
         {BranchAndBoundOptions{}, BranchAndBoundOptions{.branching = BranchingRule::kFirstViolated},
          BranchAndBoundOptions{.warm_start = false, .root_heuristic = false}}) {
      const BranchAndBoundResult result = BranchAndBound(options).solve(problem);
      if (!matches_reference(result, reference, trial)) continue;
      EXPECT_NEAR(resolve_choices(problem, result.choices), result.objective,
                  1e-8 * (1.0 + std::abs(reference)));
    }
    feasible += std::isfinite(reference);
  });
  // The generator mostly makes feasible problems whose disjunctions move the optimum: the test bites.
  EXPECT_GT(feasible, 150);
  EXPECT_GT(binding, 150);
}

// Lazy disjunctions: the same 200 problems given with none of their disjunctions, each
// separated when a node solution violates it (every alternative by more than 1e-9). The
// optimum equals enumeration's (1e-8 relative, as above), the solution satisfies every
// disjunction, and most problems needed separations.
TEST(BranchAndBound, LazyDisjunctionsReachTheSameOptimum) {
  int separated = 0;
  for_each_seeded_problem([&](int trial, const DisjunctiveQp& problem, double reference) {
    DisjunctiveQp lazy{problem.qp, {}};
    std::vector<char> given(problem.disjunctions.size(), 0);
    auto separate = [&](const Eigen::VectorXd& x) {
      std::vector<Disjunction> more;
      for (size_t k = 0; k < problem.disjunctions.size(); ++k) {
        const Disjunction& d = problem.disjunctions[k];
        if (!given[k] && ((d.rows * x - d.values).array() > 1e-9).all()) given[k] = 1, more.push_back(d);
      }
      return more;
    };
    const BranchAndBoundResult result = BranchAndBound({.separate = separate}).solve(lazy);
    if (!matches_reference(result, reference, trial)) return;
    for (const Disjunction& d : problem.disjunctions)
      EXPECT_LE((d.rows * result.primal - d.values).minCoeff(), 1e-7) << trial;
    EXPECT_EQ(result.disjunctions, std::count(given.begin(), given.end(), 1));
    separated += result.separations > 0;
  });
  EXPECT_GT(separated, 150);
}

// A start point (BranchAndBoundOptions::start): the same 200 problems started from their own
// optimum (a point that meets every constraint and disjunction) and from the unconstrained
// optimum (which every disjunction cuts off). The optimum equals enumeration's either way
// (1e-8 relative). The accepted start is the first incumbent before any node: no callback (no
// better point exists), never more nodes than without it, and fewer on many trees when the
// search would otherwise dive for its first incumbent. The other start is ignored: the same
// search as without one.
TEST(BranchAndBound, AStartPointIsTheFirstIncumbentOnlyWhenItMeetsEveryDisjunction) {
  int started = 0, fewer = 0;
  for_each_seeded_problem([&](int trial, const DisjunctiveQp& problem, double reference) {
    const BranchAndBoundResult plain = BranchAndBound().solve(problem);
    if (!matches_reference(plain, reference, trial)) return;
    int calls = 0;
    const BranchAndBoundResult from_optimum =
        BranchAndBound({.on_incumbent = [&](const Incumbent&) { ++calls; }, .start = plain.primal})
            .solve(problem);
    ASSERT_TRUE(matches_reference(from_optimum, reference, trial));
    EXPECT_EQ(calls, 0) << trial;  // nothing better than the start exists
    EXPECT_EQ(from_optimum.time_to_first_s, from_optimum.time_to_optimal_s) << trial;
    EXPECT_LE(from_optimum.nodes, plain.nodes) << trial;
    // Without the root heuristic's incumbent, the search dives until it finds one: the start
    // prunes that dive.
    const BranchAndBoundResult diving = BranchAndBound({.root_heuristic = false}).solve(problem);
    const BranchAndBoundResult pruned =
        BranchAndBound({.root_heuristic = false, .start = plain.primal}).solve(problem);
    EXPECT_LE(pruned.nodes, diving.nodes) << trial;
    fewer += pruned.nodes < diving.nodes;
    ++started;
    const Eigen::VectorXd root = DualActiveSetQp().solve(problem.qp).primal;
    const BranchAndBoundResult from_root = BranchAndBound({.start = root}).solve(problem);
    ASSERT_TRUE(matches_reference(from_root, reference, trial));
    EXPECT_EQ(from_root.nodes, plain.nodes) << trial;  // the same search as without a start
  });
  EXPECT_GT(started, 150);
  EXPECT_GT(fewer, 30);  // the start prunes (44 of the 170 feasible trees)
}

// A node limit stops the search with an honest gap: bound ≤ objective, and the objective is
// that of its choices; incumbents arrive with decreasing objectives and valid bounds.
TEST(BranchAndBound, LimitsGiveHonestGapsAndIncumbentsImprove) {
  std::mt19937 rng(7);
  int limited = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const DisjunctiveQp problem = random_problem(8, 8, rng);
    std::vector<Incumbent> incumbents;
    BranchAndBoundOptions options{.node_limit = 12};
    options.on_incumbent = [&](const Incumbent& incumbent) { incumbents.push_back(incumbent); };
    const BranchAndBoundResult result = BranchAndBound(options).solve(problem);
    if (!result.has_solution()) continue;
    EXPECT_LE(result.bound, result.objective + 1e-12);
    EXPECT_NEAR(result.gap, (result.objective - result.bound) / std::max(std::abs(result.objective), 1e-10),
                1e-12);
    EXPECT_NEAR(resolve_choices(problem, result.choices), result.objective,
                1e-8 * (1.0 + std::abs(result.objective)));
    ASSERT_EQ(static_cast<int>(incumbents.size()), result.incumbents);
    for (size_t i = 1; i < incumbents.size(); ++i)
      EXPECT_LT(incumbents[i].objective, incumbents[i - 1].objective);
    for (const Incumbent& incumbent : incumbents) EXPECT_LE(incumbent.bound, incumbent.objective + 1e-12);
    const BranchAndBoundResult full = BranchAndBound().solve(problem);
    EXPECT_GE(result.objective, full.objective - 1e-9 * (1 + std::abs(full.objective)));
    EXPECT_LE(result.bound, full.objective + 1e-9 * (1 + std::abs(full.objective)));
    limited += result.status == SearchStatus::kFeasible;
  }
  EXPECT_GT(limited, 0);  // some searches really were cut short
}

// The search says which limit ended it: none when it closed, the node limit, the time limit
// (zero: before the first node), or an interruption; the status agrees with it.
TEST(BranchAndBound, ReportsWhichLimitStoppedIt) {
  std::mt19937 rng(7);
  int cut = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const DisjunctiveQp problem = random_problem(8, 8, rng);
    const BranchAndBoundResult full = BranchAndBound().solve(problem);
    EXPECT_EQ(full.stopped_by, SearchStop::kNone);
    EXPECT_TRUE(full.status == SearchStatus::kOptimal || full.status == SearchStatus::kInfeasible);
    const BranchAndBoundResult nodes = BranchAndBound({.node_limit = 12}).solve(problem);
    if (nodes.status == SearchStatus::kFeasible || nodes.status == SearchStatus::kNoSolution) {
      EXPECT_EQ(nodes.stopped_by, SearchStop::kNodeLimit);
      ++cut;
    }
    if (full.nodes <= 2) continue;  // closed at the root: no loop to stop
    const BranchAndBoundResult timed = BranchAndBound({.time_limit_s = 0.0}).solve(problem);
    EXPECT_EQ(timed.stopped_by, SearchStop::kTimeLimit);
    const BranchAndBoundResult interrupted =
        BranchAndBound({.interrupted = [] { return true; }}).solve(problem);
    EXPECT_EQ(interrupted.stopped_by, SearchStop::kInterrupted);
    EXPECT_NE(interrupted.status, SearchStatus::kOptimal);
  }
  EXPECT_GT(cut, 0);
  EXPECT_EQ(to_string(SearchStop::kNone), "none");
  EXPECT_EQ(to_string(SearchStop::kTimeLimit), "time_limit");
  EXPECT_EQ(to_string(SearchStop::kNodeLimit), "node_limit");
  EXPECT_EQ(to_string(SearchStop::kInterrupted), "interrupted");
}

// Every alternative contradicts an equality: infeasible, proved; the progress log prints.
TEST(BranchAndBound, InfeasibleDisjunctionIsProvedAndLogged) {
  DisjunctiveQp problem;
  problem.qp.hessian = Eigen::Matrix2d::Identity();
  problem.qp.linear_cost = Eigen::Vector2d::Zero();
  problem.qp.equality_matrix = Eigen::RowVector2d(1, 0);
  problem.qp.equality_values = Eigen::VectorXd::Constant(1, 0.0);
  problem.qp.inequality_matrix.resize(0, 2);
  problem.qp.inequality_values.resize(0);
  Disjunction d;  // x ≥ 1 or x ≤ −1, with x = 0 fixed
  d.rows = (Eigen::Matrix2d() << -1, 0, 1, 0).finished();
  d.values = Eigen::Vector2d(-1, -1);
  problem.disjunctions = {d};
  std::ostringstream log;
  const BranchAndBoundResult result = BranchAndBound({.log = &log}).solve(problem);
  EXPECT_EQ(result.status, SearchStatus::kInfeasible);
  EXPECT_NE(log.str().find("nodes"), std::string::npos);
  problem.disjunctions[0].rows(0, 0) = 0.0;  // a bad row count elsewhere is rejected up front
  problem.disjunctions[0].values.resize(1);
  EXPECT_THROW(BranchAndBound().solve(problem), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::solvers
