#pragma once
// Collision avoidance as one mixed-integer problem (thesis §7.2.3–7.2.4 for one vehicle,
// §7.3 for a team): the joint x/y/z QP of each vehicle (joint_position_qp.h) side by side,
// the cost Σ_q μ_q J_q (7.7), the time-step overlap rows (7.6) as ordinary inequalities,
// and two kinds of disjunction, solved by our branch and bound:
//   (obstacle, step) of one vehicle: outside at least one face of the obstacle inflated by
//     that vehicle's box, −n_f · r_q(t_k) ≤ −s_f(t_k);
//   (pair, time) of two vehicles: one of the six half-spaces of their separation rule
//     (7.8, team.h) on r_a(t) − r_b(t), at the union of both vehicles' steps while both fly
//     and team.refine_points times between consecutive ones.
//
// Disjunctions that cannot matter are left out without losing exactness, lazily: the branch
// and bound starts with those the unconstrained optimum violates, and every node solution
// that satisfies the ones known so far is checked against all of them; those it violates
// join the search (BranchAndBoundOptions::separate) and the node branches on them. The
// refinement times are checked only once a solution keeps every step: the worst violated one
// of each interval joins. Every node QP is a relaxation of the full problem, so bounds stay
// valid, and an incumbent satisfies every disjunction: the search's optimum is the full
// problem's, in one tree. (A cheaper a priori proof — a pair no trajectory can reach — needs
// bounds on where the vehicles can be, which a problem does not give in general.)
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/plan_options.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <Eigen/Dense>

#include <functional>
#include <string>
#include <vector>

namespace snapplan::planner {

// One vehicle of the search: its joint QP and the factor from its nondimensional cost to
// its real cost (NondimensionalFrame::cost_factor with the shared position scale).
struct SearchVehicle {
  const Vehicle* vehicle = nullptr;
  size_t index = 0;  // in the problem
  const JointPositionQp* joint = nullptr;
  double cost_factor = 1.0;
};

// A better solution that satisfies every disjunction: each vehicle's QP variables, the
// objective Σ μ_q J_q and the search's lower bound at that moment (real units).
using CollisionIncumbent =
    std::function<void(const std::vector<Eigen::VectorXd>& primals, double objective, double bound)>;

// What the search gives back. status: kOptimal, kFeasible (node limit, or interrupted) or
// kTimeout (the time limit) with `primals`; kInfeasible or kSolverFailed with `message`
// otherwise. `search` reports either way (cost and bound: Σ μ_q J_q); `statistics` is the
// search's share.
struct CollisionSearchOutcome {
  PlanStatus status = PlanStatus::kNotRun;
  std::string message;
  std::vector<Eigen::VectorXd> primals;  // per vehicle
  ObstacleSearch search;
  SolveStatistics statistics;
  double n_b_obstacles = 0.0, n_b_vehicles = 0.0;  // the two terms of (7.10)
  int pair_steps = 0, refined_steps = 0;
};

class CollisionAvoidance {
 public:
  // `vehicles` in problem order; pairs are separated when there are two or more.
  CollisionAvoidance(const Problem& problem, std::vector<SearchVehicle> vehicles, const PlanOptions& options);
  // The branch and bound; `on_incumbent` (may be empty) gets each better solution found
  // before the search ends.
  CollisionSearchOutcome solve(const CollisionIncumbent& on_incumbent);

 private:
  using PositionRow = JointPositionQp::PositionRow;
  // A vehicle with its place in the variables, its steps and the positions there.
  struct Member {
    SearchVehicle given;
    int offset = 0, variables = 0;
    double weight = 1.0;  // μ_q · cost factor, relative to the largest
    Eigen::Vector3d size;
    std::vector<double> step_times;
    std::vector<PositionRow> steps;
  };
  struct ObstaclePair {
    size_t member, obstacle, step, offsets;  // offsets: where its inflated offsets start in face_offsets_
  };
  struct PairTime {
    size_t a, b;  // members
    Separation rule;
    double time;
    PositionRow row_a, row_b;
    bool at_step;  // a collision time step (else a refinement time)
  };

  void add_member(const SearchVehicle& vehicle);
  void add_pair_times(size_t a, size_t b);
  void count_variables(CollisionSearchOutcome& outcome) const;  // n_c (7.9), n_b (7.10)
  void build_convex();                                          // the QPs side by side, (7.6)
  Eigen::VectorXd member_primal(const Eigen::VectorXd& x, size_t m) const;
  bool violated(const Eigen::VectorXd& x, const ObstaclePair& pair) const;
  double slack(const Eigen::VectorXd& x, const PairTime& pair) const;
  solvers::Disjunction disjunction(const ObstaclePair& pair) const;
  solvers::Disjunction disjunction(const PairTime& pair) const;
  // The disjunctions x violates that the search has not been given yet (every step one when
  // not lazy).
  std::vector<solvers::Disjunction> take_violated(const Eigen::VectorXd& x);
  solvers::BranchAndBoundResult run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                     const CollisionIncumbent& on_incumbent,
                                                     double time_limit_s);
  PlanStatus plan_status(const solvers::BranchAndBoundResult& result, std::string& message) const;
  std::string who() const;  // "vehicle "a"" or "the team (a, b)"

  const Problem& problem_;
  const PlanOptions& options_;
  std::vector<Member> members_;
  int variables_ = 0;
  double objective_unit_ = 1.0;  // real Σ μ_q J_q per unit of the QP's objective
  solvers::DenseQp convex_;      // keyframes, inequalities, overlap rows
  std::vector<ObstaclePair> obstacle_pairs_;
  std::vector<double> face_offsets_;
  std::vector<PairTime> pair_times_;
  std::vector<char> obstacle_used_, pair_used_;  // given to the search
};

}  // namespace snapplan::planner
