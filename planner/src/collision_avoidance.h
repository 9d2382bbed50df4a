#pragma once
// Collision avoidance as one mixed-integer problem (thesis §7.2.3–7.2.4 for one vehicle,
// §7.3 for a team): the joint x/y/z QP of each vehicle (joint_position_qp.h) side by side,
// the cost Σ_q μ_q J_q (7.7), the time-step overlap rows (7.6) as ordinary inequalities,
// and two kinds of disjunction, solved by our branch and bound:
//   (obstacle, times) of one vehicle: outside one face of the obstacle inflated by that
//     vehicle's box, −n_f · r_q(t) ≤ −s_f(t);
//   (pair, times) of two vehicles: on one of the six sides of their separation rule (7.8,
//     team.h), a half-space on r_a(t) − r_b(t).
// The times: a vehicle's collision steps (for a pair, the union of both vehicles' steps while
// both fly) and collision.refine_points equally spaced times between consecutive ones.
// With collision.per_interval, one disjunction per interval between consecutive steps whose
// alternative holds at all of its times (Disjunction::rows_per_alternative): the chosen face
// cannot change between two steps, so the path between them cannot cut across an obstacle's
// corner or edge (only the curve's bulge between neighbouring times remains, which shrinks
// with their square spacing). Without it, the thesis's one disjunction per step, and the
// refinement times join only where a candidate plan breaks them.
// With collision.guarantee continuous (the default), an interval's points are instead the
// Bernstein control points of the position (for a pair, of r_a − r_b) on it
// (JointPositionQp::control_point_positions): the path there lies in their hull, so the
// alternative chosen holds for the whole interval, not only at times, and the search's plans
// keep out of every inflated obstacle everywhere. The condition is sufficient: near an
// obstacle the hull bulges beyond the curve by O(h²) in the interval length h, so more steps
// make it tighter. A moving obstacle's face is taken where it reaches farthest during the
// interval. Control points the keyframes fix are decided here, as fixed steps are.
//
// Disjunctions that cannot matter are left out without losing exactness, lazily: the branch
// and bound starts with those the unconstrained optimum violates, and every node solution
// that satisfies the ones known so far is checked against all of them; those it violates
// join the search (BranchAndBoundOptions::separate) and the node branches on them. Every node
// QP is a relaxation of the full problem, so bounds stay valid, and an incumbent satisfies
// every disjunction: the search's optimum is the full problem's, in one tree. (A cheaper a
// priori proof — a pair no trajectory can reach — needs bounds on where the vehicles can be,
// which a problem does not give in general.)
#include "snapplan/planner/formulation/joint_position_qp.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/plan_options.h"
#include "snapplan/solvers/branch_and_bound.h"

#include <Eigen/Dense>

#include <functional>
#include <optional>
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
  int pair_steps = 0, refined_steps = 0;           // pair disjunctions at steps, added refinement times
};

// The collision steps of a search: per vehicle (its obstacles' intervals), and per pair of
// vehicles a < b in order (0-1, 0-2, …, 1-2, …), increasing. Empty: the defaults — a
// vehicle's n_k per segment (collision_steps), a pair's those of both while both fly
// (common_steps).
struct CollisionSteps {
  std::vector<std::vector<double>> vehicles, pairs;
  std::vector<std::vector<double>> added_vehicles, added_pairs;  // the steps binding_steps added
};

class CollisionAvoidance {
 public:
  // `vehicles` in problem order; pairs are separated when there are two or more.
  CollisionAvoidance(const Problem& problem, std::vector<SearchVehicle> vehicles, const PlanOptions& options,
                     CollisionSteps steps = {});
  // The branch and bound; `on_incumbent` (may be empty) gets each better solution found
  // before the search ends. `start` (the vehicles' QP variables, or empty): a solution of a
  // tighter restriction of this problem, the search's first incumbent
  // (BranchAndBoundOptions::start).
  CollisionSearchOutcome solve(const CollisionIncumbent& on_incumbent, const Eigen::VectorXd& start = {});
  // The search near `start`, a solution of the coarser restriction binding_steps split: every
  // interval that was not split keeps the alternative that holds best at `start`, so only the
  // new intervals branch — a small tree, whose optimum is a solution of this restriction at
  // most as costly as `start` (a heuristic for the full search: it proves nothing about it).
  CollisionSearchOutcome solve_near(const Eigen::VectorXd& start);
  // Continuous, after a solve with a solution: the steps with the middle of each interval
  // added where the restriction binds that solution (binds). Midpoints only, so every split
  // interval is nested in the given ones, as the certificates' halving (clearance_check.h)
  // follows. `split` gets how many intervals; nullopt when none.
  std::optional<CollisionSteps> binding_steps(int& split) const;
  std::string who() const;  // "vehicle "a"" or "the team (a, b)": what messages name

 private:
  using PositionRow = JointPositionQp::PositionRow;
  // Times at which something is imposed, with the positions there: a vehicle's steps and the
  // refinement times between them, or a pair's (rows of both vehicles).
  struct Grid {
    std::vector<double> times;
    std::vector<std::pair<double, double>> spans;  // what a point holds for: [t, t], or its interval
    std::vector<char> at_step;                     // continuous: an interval's first control point
    std::vector<PositionRow> a, b;                 // b: a pair's second vehicle
    // Where the keyframes fix the position (of both vehicles of a pair): then the position
    // (r_a − r_b) is this constant, and a row there would be a combination of the equality
    // rows — degenerate for the QP — so it is decided here instead (disjunction()).
    std::vector<std::optional<Eigen::Vector3d>> fixed;
  };
  struct Member {
    SearchVehicle given;
    std::vector<double> steps, added;  // collision steps; those binding_steps added (sorted)
    int offset = 0, variables = 0;
    double weight = 1.0;  // μ_q · cost factor, relative to the largest
    Eigen::Vector3d size;
    Grid grid;
  };
  struct Pair {
    size_t a, b;  // members
    std::vector<double> steps, added;
    size_t index = 0;  // in CollisionSteps::pairs
    Separation rule;
    Grid grid;
  };
  // One disjunction: an obstacle (or a pair) at points first … first + count − 1 of its
  // member's (pair's) grid, one alternative for all of them.
  struct Item {
    bool pair = false;
    size_t owner = 0;  // member, or pair
    size_t obstacle = 0;
    size_t first = 0, count = 1;
    size_t offsets = 0, offset_stride = 0;  // inflated face offsets of point i at offsets + i · stride
    bool refinement = false;                // a single refinement time, added lazily (per step)
  };

  bool continuous() const;  // collision.guarantee
  void add_member(const SearchVehicle& vehicle, std::vector<double> steps);
  void add_pair(size_t a, size_t b, size_t index, std::vector<double> steps);
  static void add_point(Grid& grid, const EnforcedTime& time, const PositionRow& a,
                        const std::optional<PositionRow>& b, const std::optional<Eigen::Vector3d>& fixed);
  static void add_interval(Grid& grid, double t0, double t1, const std::vector<PositionRow>& a,
                           const std::vector<PositionRow>& b,
                           const std::vector<std::optional<Eigen::Vector3d>>& fixed);
  void add_items();
  void add_obstacle_item(size_t member, size_t obstacle, size_t first, size_t count, bool refinement);
  void count_variables(CollisionSearchOutcome& outcome) const;  // n_c (7.9), n_b (7.10)
  void build_convex();                                          // the QPs side by side, (7.6)
  Eigen::VectorXd member_primal(const Eigen::VectorXd& x, size_t m) const;
  // The half-spaces of alternative `alternative` at point i of an item: direction d and value
  // v of d · (r_a − r_b) ≥ v (obstacles: d = −n_f, v = −s_f, r_b = 0).
  std::pair<Eigen::Vector3d, double> side(const Item& item, int alternative, size_t i) const;
  int alternatives(const Item& item) const;
  // The positions at x on every grid point: per member, then per pair r_a − r_b.
  using Positions = std::vector<std::vector<Eigen::Vector3d>>;
  Positions positions(const Eigen::VectorXd& x) const;
  // The alternative whose largest failure over the item's points is least, and that failure
  // (how far it fails; > 0: the item is violated).
  std::pair<int, double> nearest(const Positions& at, const Item& item) const;
  double violation(const Positions& at, const Item& item) const { return nearest(at, item).second; }
  bool binds(const Positions& at, const Item& item) const;
  solvers::Disjunction disjunction(const Item& item) const;
  bool split_now(const Item& item) const;  // its interval is one binding_steps made
  // The disjunctions x violates that the search has not been given yet (every one when not
  // lazy); per step, the refinement times once x keeps every step.
  std::vector<solvers::Disjunction> take_violated(const Eigen::VectorXd& x);
  void refine(const Positions& at, std::vector<solvers::Disjunction>& more);
  solvers::BranchAndBoundResult run_branch_and_bound(const solvers::DisjunctiveQp& relaxed,
                                                     const CollisionIncumbent& on_incumbent,
                                                     double time_limit_s, const Eigen::VectorXd& start);
  PlanStatus plan_status(const solvers::BranchAndBoundResult& result, std::string& message) const;

  const Problem& problem_;
  const PlanOptions& options_;
  std::vector<Member> members_;
  std::vector<Pair> pairs_;
  size_t pair_slots_ = 0;  // CollisionSteps::pairs of this team
  int variables_ = 0;
  double objective_unit_ = 1.0;  // real Σ μ_q J_q per unit of the QP's objective
  solvers::DenseQp convex_;      // keyframes, inequalities, overlap rows
  std::vector<Item> items_;
  std::vector<char> used_;  // per item: given to the search
  std::vector<double> face_offsets_;
  Eigen::VectorXd solution_;  // the last solve's, if it found one
  Eigen::VectorXd near_;      // solve_near's start: intervals not split keep its alternatives
};

// The search, refined where the continuous guarantee is too strict:
// - when the restriction (collision.guarantee continuous) is infeasible, every interval is
//   split at its middle — n_k → 2 n_k + 1 steps, so each new interval is half of an old one
//   and the new restriction contains the old (the halves' hulls lie in the whole's) — and the
//   search runs again in the time left, at most kRefinements times and up to
//   kMaxRefinedSteps; search.steps_per_segment says which n_k it used. When the time limit
//   leaves no time for a refinement that would run, the status is kSolverFailed, not
//   kInfeasible (the restriction, not the problem, was infeasible);
// - then, where the restriction binds the optimum (binding_steps), those intervals are split
//   at their middle. The search near the optimum (solve_near: only the new intervals branch,
//   a small tree) says whether that gains: when it lowers the cost by less than
//   PlanOptions::obstacle_refinement_tolerance (relative), the refinement stops. Else the
//   full search of the finer restriction runs from what it found, so the cost never rises;
//   a full search that does not close is dropped (its work counted), and the plan stays the
//   last one proven optimal. At most PlanOptions::obstacle_refinement_rounds rounds, twice the
//   nodes of the searches before them in all, and the time limit. search.split_intervals and
//   split_rounds say what it took. The node budget ends the rounds the same way on every
//   machine; when the time limit ends them instead (before a round, or a round's search
//   stopped by it), the plan is the last proven optimum with status kTimeout: an `optimal`
//   never depends on how fast the machine is.
inline constexpr int kRefinements = 2;
inline constexpr int kMaxRefinedSteps = 200;  // validation's limit of collision.steps_per_segment
CollisionSearchOutcome search_collisions(const Problem& problem, const std::vector<SearchVehicle>& vehicles,
                                         const PlanOptions& options, const CollisionIncumbent& on_incumbent);

}  // namespace snapplan::planner
