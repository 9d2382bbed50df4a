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
#include "joint_position_qp.h"

#include "snapplan/planner/plan.h"

#include <functional>

namespace snapplan::planner {

// A better primal that avoids every (obstacle, step) pair, with the search's lower bound at
// that moment (both nondimensional, as the QP's objective).
using ObstacleIncumbent = std::function<void(const Eigen::VectorXd& primal, double objective, double bound)>;

// kOptimal, kFeasible (node limit, or plan_options.interrupted) or kTimeout with `primal`
// (the QP's variables); kInfeasible or kSolverFailed with `message` otherwise. `search`
// reports either way. `on_incumbent` (may be empty) gets each better avoiding primal found
// before the search ends.
PlanStatus solve_around_obstacles(const Problem& problem, const Vehicle& vehicle, const JointPositionQp& joint,
                                  const PlanOptions& plan_options, const ObstacleIncumbent& on_incumbent,
                                  Eigen::VectorXd& primal, SolveStatistics& statistics, std::string& message,
                                  ObstacleSearch& search);

// The FCL clearance check of a planned trajectory (ClearanceReport in plan.h): the real
// shape, not inflated, along the whole trajectory against every obstacle.
ClearanceReport check_clearance(const Problem& problem, const Vehicle& vehicle, const VehiclePlan& plan);

}  // namespace snapplan::planner
