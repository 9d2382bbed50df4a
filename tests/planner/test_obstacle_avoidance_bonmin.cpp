// Our branch and bound against Bonmin (COIN-OR's MINLP solver, used here and nowhere in the
// product) on obstacle problems too large to enumerate: the independent power-basis
// formulation of reference_obstacles.h written in the thesis's big-M form (7.5) — binaries
// b_f per face, n_f x ≤ s_f + M b_f, Σ_f b_f ≤ n_f − 1 — and solved by Bonmin's B-BB (exact
// for this convex MIQP). Its optimum must equal the planner's and our branch and bound's
// on the same reference MIQP.
#include "reference_obstacles.h"
#include "scenarios.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/model/vehicle_model.h"

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

namespace snapplan::testing {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// The big-M form of a reference MIQP. M = 100 m: every plan here stays within a few metres
// of the origin, so a face's slack never reaches M and the big-M form is exact.
class BigMProblem : public Bonmin::TMINLP {
 public:
  explicit BigMProblem(const ReferenceMiqp& miqp) : miqp_(miqp) {
    for (const auto& d : miqp.disjunctions) faces_ += d.alternatives();
  }
  double objective = INFINITY;
  bool solved = false;

  bool get_variables_types(Index n, VariableType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = i < variables() ? CONTINUOUS : BINARY;
    return true;
  }
  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = i < variables() ? Ipopt::TNLP::NON_LINEAR : Ipopt::TNLP::LINEAR;
    return true;
  }
  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i) types[i] = Ipopt::TNLP::LINEAR;
    return true;
  }
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jacobian, Index& nnz_hessian,
                    Ipopt::TNLP::IndexStyleEnum& style) override {
    n = variables() + faces_;
    m = equalities() + inequalities() + faces_ + static_cast<Index>(miqp_.disjunctions.size());
    nnz_jacobian = (equalities() + inequalities()) * variables() + faces_ * (variables() + 1) + faces_;
    nnz_hessian = variables() * (variables() + 1) / 2;
    style = Ipopt::TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = i < variables() ? -1e19 : 0.0;
      x_u[i] = i < variables() ? 1e19 : 1.0;
    }
    Index row = 0;
    for (Index r = 0; r < equalities(); ++r, ++row) g_l[row] = g_u[row] = miqp_.qp.equality_values[r];
    for (Index r = 0; r < inequalities(); ++r, ++row)
      g_l[row] = -1e19, g_u[row] = miqp_.qp.inequality_values[r];
    for (const auto& d : miqp_.disjunctions)
      for (Index f = 0; f < d.alternatives(); ++f, ++row) g_l[row] = -1e19, g_u[row] = d.values[f];
    for (const auto& d : miqp_.disjunctions) g_l[row] = -1e19, g_u[row++] = d.alternatives() - 1;
    return row == m;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& value) override {
    const Eigen::Map<const Eigen::VectorXd> c(x, variables());
    value = 0.5 * c.dot(miqp_.qp.hessian * c);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* gradient) override {
    const Eigen::Map<const Eigen::VectorXd> c(x, variables());
    Eigen::Map<Eigen::VectorXd>(gradient, variables()) = miqp_.qp.hessian * c;
    for (Index i = variables(); i < n; ++i) gradient[i] = 0.0;
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> c(x, variables());
    Index row = 0, binary = variables();
    for (Index r = 0; r < equalities(); ++r) g[row++] = miqp_.qp.equality_matrix.row(r).dot(c);
    for (Index r = 0; r < inequalities(); ++r) g[row++] = miqp_.qp.inequality_matrix.row(r).dot(c);
    for (const auto& d : miqp_.disjunctions)
      for (Index f = 0; f < d.alternatives(); ++f) g[row++] = d.rows.row(f).dot(c) - kBigM * x[binary++];
    binary = variables();
    for (const auto& d : miqp_.disjunctions) {
      double sum = 0.0;
      for (Index f = 0; f < d.alternatives(); ++f) sum += x[binary++];
      g[row++] = sum;
    }
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    Index k = 0, row = 0;
    auto dense = [&](const Eigen::RowVectorXd* coefficients) {
      for (Index j = 0; j < variables(); ++j, ++k) {
        if (rows)
          rows[k] = row, cols[k] = j;
        else
          values[k] = (*coefficients)[j];
      }
    };
    for (Index r = 0; r < equalities(); ++r, ++row) {
      const Eigen::RowVectorXd line = miqp_.qp.equality_matrix.row(r);
      dense(&line);
    }
    for (Index r = 0; r < inequalities(); ++r, ++row) {
      const Eigen::RowVectorXd line = miqp_.qp.inequality_matrix.row(r);
      dense(&line);
    }
    Index binary = variables();
    for (const auto& d : miqp_.disjunctions)
      for (Index f = 0; f < d.alternatives(); ++f, ++row) {
        const Eigen::RowVectorXd line = d.rows.row(f);
        dense(&line);
        if (rows)
          rows[k] = row, cols[k] = binary;
        else
          values[k] = -kBigM;
        ++k;
        ++binary;
      }
    binary = variables();
    for (const auto& d : miqp_.disjunctions) {
      for (Index f = 0; f < d.alternatives(); ++f, ++k) {
        if (rows)
          rows[k] = row, cols[k] = binary++;
        else
          values[k] = 1.0;
      }
      ++row;
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < variables(); ++i)
      for (Index j = 0; j <= i; ++j, ++k) {
        if (rows)
          rows[k] = i, cols[k] = j;
        else
          values[k] = factor * miqp_.qp.hessian(i, j);
      }
    return true;
  }
  void finalize_solution(TMINLP::SolverReturn status, Index, const Number*, Number value) override {
    solved = status == TMINLP::SUCCESS;
    objective = value;
  }
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

 private:
  static constexpr double kBigM = 100.0;
  Index variables() const { return static_cast<Index>(miqp_.qp.variables()); }
  Index equalities() const { return static_cast<Index>(miqp_.qp.equality_matrix.rows()); }
  Index inequalities() const { return static_cast<Index>(miqp_.qp.inequality_matrix.rows()); }
  const ReferenceMiqp& miqp_;
  Index faces_ = 0;
};

double bonmin_optimum(const ReferenceMiqp& miqp) {
  Ipopt::SmartPtr<BigMProblem> problem = new BigMProblem(miqp);
  Bonmin::BonminSetup setup;
  setup.initializeOptionsAndJournalist();
  setup.options()->SetStringValue("bonmin.algorithm", "B-BB");
  setup.options()->SetNumericValue("bonmin.allowable_fraction_gap", 1e-9);
  setup.options()->SetNumericValue("bonmin.allowable_gap", 1e-9);
  setup.options()->SetNumericValue("bonmin.integer_tolerance", 1e-9);
  setup.options()->SetNumericValue("tol", 1e-11);
  setup.options()->SetIntegerValue("print_level", 0);
  setup.options()->SetIntegerValue("bonmin.bb_log_level", 0);
  setup.options()->SetIntegerValue("bonmin.nlp_log_level", 0);
  setup.initialize(Ipopt::GetRawPtr(problem));
  Bonmin::Bab bab;
  bab(setup);
  EXPECT_TRUE(problem->solved);
  return problem->objective;
}

// 2 obstacles × 6 steps (12 disjunctions of 6 faces: 6¹² assignments, beyond enumeration),
// 4 seeded scenes of the enumeration test's generator: the planner's cost, our branch and
// bound on the reference MIQP and Bonmin's big-M optimum agree to 1e-6 relative (Bonmin's
// node QPs are interior-point solves to 1e-11; ours are exact active-set solves).
TEST(ObstaclesBonmin, BranchAndBoundMatchesBonmin) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 4; ++trial) {
    planner::Problem problem = scenarios::with_rest_ends(
        {scenarios::point(0, 0, 0, 1), scenarios::point(4.0 + unit(rng), 4, 2 * unit(rng) - 1, 1)});
    problem.basis.coefficients = 10;
    problem.collision.steps_per_segment = 6;
    problem.collision.overlap = false;
    problem.collision.refine_points = 0;  // the reference imposes the steps only, a face per step
    problem.collision.per_interval = false;
    problem.collision.guarantee = planner::Guarantee::kSamples;
    for (int o = 0; o < 2; ++o) {
      const Eigen::Vector3d centre(1.3 + 1.4 * o + 0.2 * unit(rng), 0.4 * unit(rng) - 0.2,
                                   1.0 + 0.2 * (unit(rng) - 0.5));
      const Eigen::Vector3d half(0.15 + 0.1 * unit(rng), 0.2 + 0.3 * unit(rng), 0.2 + 0.2 * unit(rng));
      problem.obstacles.push_back({"box" + std::to_string(o),
                                   geometry::ConvexPolytope::from_box({centre - half, centre + half}),
                                   {},
                                   {}});
    }
    const ReferenceMiqp miqp = reference_obstacle_miqp(problem);
    const planner::Plan plan = planner::plan_keyframes(problem, {.feasibility = false});
    ASSERT_TRUE(plan.status == planner::PlanStatus::kOptimal ||
                plan.status == planner::PlanStatus::kCollision)
        << plan.report();
    const solvers::BranchAndBoundResult ours = solvers::BranchAndBound().solve({miqp.qp, miqp.disjunctions});
    ASSERT_EQ(ours.status, solvers::SearchStatus::kOptimal);
    const auto start = std::chrono::steady_clock::now();
    const double bonmin = bonmin_optimum(miqp);
    // For the record (not a test of speed): both solve times, and our node count.
    RecordProperty(
        "trial" + std::to_string(trial),
        "ours " + std::to_string(ours.time_s) + " s in " + std::to_string(ours.nodes) + " nodes, Bonmin " +
            std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
            " s");
    EXPECT_NEAR(ours.objective, bonmin, 1e-6 * bonmin) << trial;
    EXPECT_NEAR(plan.vehicles[0].cost, bonmin, 1e-6 * bonmin) << trial;
    EXPECT_GT(plan.vehicles[0].obstacle_search->disjunctions_used, 0) << trial;  // it had to go around
    ++compared;
  }
  EXPECT_EQ(compared, 4);
}

// Teams (thesis §7.3) too large to enumerate, a face per step: two weighted Hummingbirds
// swapping past a box (5 steps: 5 pair and 10 obstacle disjunctions, 6¹⁵ assignments) and
// three swapping around a point (3 steps: 9 pair disjunctions, 6⁹). The planner's Σ μ_q J_q,
// our branch and bound on the reference MIQP and Bonmin's big-M optimum agree to 1e-6.
TEST(ObstaclesBonmin, TeamOptimumMatchesBonmin) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2; ++trial) {
    const bool three = trial == 1;
    planner::Problem problem =
        three ? scenarios::team({"hummingbird", "hummingbird", "hummingbird"},
                                {{{0, 0, 1}}, {{3, 0.1, 1}}, {{1.5, 2.5, 1.1}}},
                                {{{3, 0, 1}}, {{0, 0.1, 1}}, {{1.5, -2.5, 1.1}}}, 4.0)
              : scenarios::team({"hummingbird", "hummingbird"}, {{{0, 0, 1}}, {{3, 0.2 * unit(rng), 1}}},
                                {{{3, 0, 1}}, {{0, 0.2 * unit(rng), 1}}}, 4.0);
    problem.basis.coefficients = 10;
    problem.collision.steps_per_segment = three ? 3 : 5;  // odd: the crossing at t = 2 s is a step
    problem.collision.overlap = false;
    problem.collision.refine_points = 0;  // the reference imposes the steps only, a face per step
    problem.collision.per_interval = false;
    problem.collision.guarantee = planner::Guarantee::kSamples;
    problem.collision.relative_gap = 1e-9;
    for (planner::Vehicle& vehicle : problem.vehicles) vehicle.weight = 0.5 + unit(rng);
    if (!three) {
      const Eigen::Vector3d centre(1.5, 0.9 + 0.3 * unit(rng), 1.0), half(0.25, 0.25, 0.6);
      problem.obstacles.push_back(
          {"box", geometry::ConvexPolytope::from_box({centre - half, centre + half}), {}, {}});
    }
    const ReferenceMiqp miqp = reference_obstacle_miqp(problem);
    const planner::Plan plan = planner::plan_keyframes(problem, {.feasibility = false});
    ASSERT_TRUE(plan.ok() || plan.status == planner::PlanStatus::kCollision) << plan.report();
    ASSERT_TRUE(plan.team && plan.team->joint) << trial;
    const solvers::BranchAndBoundResult ours = solvers::BranchAndBound().solve({miqp.qp, miqp.disjunctions});
    ASSERT_EQ(ours.status, solvers::SearchStatus::kOptimal);
    const double bonmin = bonmin_optimum(miqp);
    EXPECT_NEAR(ours.objective, bonmin, 1e-6 * bonmin) << trial;
    EXPECT_NEAR(plan.team->weighted_cost, bonmin, 1e-6 * bonmin) << trial;
  }
}

}  // namespace
}  // namespace snapplan::testing
