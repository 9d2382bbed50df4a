#pragma once
// Obstacle avoidance for one vehicle (thesis §7.2.3–7.2.4): the joint x/y/z QP of
// joint_position_qp.h, the time-step overlap rows (7.6) as ordinary inequalities, and per
// (obstacle, time step) the disjunction "outside at least one face of the inflated
// obstacle", −n_f · r(t_k) ≤ −s_f(t_k), solved by our branch and bound.
//
// Pairs that cannot matter are left out without losing exactness, lazily: the branch and
// bound starts with the pairs the obstacle-free optimum violates, and every node solution
// that satisfies the pairs known so far is checked against all of them; those it violates
// join the search (BranchAndBoundOptions::separate) and the node branches on them. Every
// node QP is a relaxation of the full problem, so bounds stay valid, and an incumbent avoids
// every pair: the search's optimum is the full problem's, in one tree. (A cheaper a priori
// proof — a pair whose obstacle no trajectory can reach — needs bounds on where the vehicle
// can be, which a problem does not give in general.)
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/plan_options.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <Eigen/Dense>

#include <functional>
#include <string>
#include <vector>

namespace snapplan::planner {

// A better primal that avoids every (obstacle, step) pair, with the search's lower bound at
// that moment (both nondimensional, as the QP's objective).
using ObstacleIncumbent = std::function<void(const Eigen::VectorXd& primal, double objective, double bound)>;

// What the search gives back. status: kOptimal, kFeasible (node limit, or interrupted) or
// kTimeout (the time limit) with `primal` (the QP's variables, nondimensional); kInfeasible
// or kSolverFailed with `message` otherwise. `search` reports either way (its cost and bound
// still nondimensional: the caller converts); `statistics` is this vehicle's share.
struct ObstacleSearchOutcome {
  PlanStatus status = PlanStatus::kNotRun;
  std::string message;
  Eigen::VectorXd primal;
  ObstacleSearch search;
  SolveStatistics statistics;
};

// The obstacle-avoidance problem of one vehicle, built once: the convex QP with the overlap
// rows, every (obstacle, step) pair with its inflated face offsets, and the map from the
// QP's variables to the positions at the steps.
class ObstacleAvoidance {
 public:
  ObstacleAvoidance(const Problem& problem, const Vehicle& vehicle, const JointPositionQp& joint,
                    const PlanOptions& options);
  // The branch and bound over the pairs; `on_incumbent` (may be empty) gets each better
  // avoiding primal found before the search ends.
  ObstacleSearchOutcome solve(const ObstacleIncumbent& on_incumbent);

 private:
  // A time at which every obstacle is imposed, on its segment.
  struct Step {
    int segment;
    double time;
  };
  struct Pair {
    size_t obstacle, step, offsets;  // offsets: where the inflated offsets start in pair_offsets_
  };

  void count_variables(ObstacleSearch& search) const;  // n_c (7.9), n_b (7.10), big-M binaries
  void add_overlap_rows();                             // (7.6) into convex_
  void build_pairs();
  void build_position_rows();
  bool violated(const Eigen::VectorXd& at_steps, const Pair& pair) const;
  solvers::Disjunction disjunction(const Pair& pair) const;
  // The pairs x violates that the search has not been given yet (every one when not lazy).
  std::vector<solvers::Disjunction> take_violated_pairs(const Eigen::VectorXd& x);
  solvers::BranchAndBoundResult run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                     const ObstacleIncumbent& on_incumbent,
                                                     double time_limit_s);
  // The plan status and message the search's result stands for.
  PlanStatus plan_status(const solvers::BranchAndBoundResult& result, std::string& message) const;
  std::string infeasible_root_message(const solvers::QpResult& root) const;

  const Problem& problem_;
  const Vehicle& vehicle_;
  const JointPositionQp& joint_;
  const PlanOptions& options_;
  const int variables_;
  Eigen::Vector3d size_;  // the vehicle's collision box
  std::vector<Step> steps_;
  solvers::DenseQp convex_;  // keyframes, inequalities, overlap rows
  std::vector<Pair> pairs_;
  std::vector<double> pair_offsets_;
  std::vector<char> used_;  // per pair: given to the search
  // r(t_k) = position_rows_ x + position_shifts_ (3 rows per step).
  Eigen::MatrixXd position_rows_;
  Eigen::VectorXd position_shifts_;
};

}  // namespace snapplan::planner
