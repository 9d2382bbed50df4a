#include "snapplan/solvers/sparse_dual_active_set_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace snapplan::solvers {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// Directions u and z are solved only to this scaled KKT residual: the point that is returned
// is corrected to full accuracy at the end (minimise_on_active_set), so their error only
// perturbs the path, while refinement to 1e-14 would double each solve.
constexpr double kDirectionTolerance = 1e-12;
// A unit row p is pinned — no direction free of the equalities moves g_pᵀx — when
// u_pᵀHu_p is below kPinned/‖H‖∞: u_p is then rounding (~1e-10 at kDirectionTolerance), and
// so its square ~1e-20, while rows the free directions reach have shown 1e-10 and more
// (heavily constrained sample rows of the corridor tests). It depends on the active rows
// when its new Schur pivot z_pᵀHz_p is below kDependence times u_pᵀHu_p.
constexpr double kPinned = 1e-16;
// z is taken as orthogonal to the active rows once |G_W z| is below this fraction of |G_W u_p|:
// enough to tell vanished pivots from small ones (the motion-limit tests), while 1e-12, the
// directions' own accuracy, costs another solve at most steps (three hoops 0.9 → 2.0 ms).
constexpr double kOrthogonality = 1e-9;
constexpr double kAgreement = 0.5;
constexpr double kDependence = 1e-9;

// Why the equality-constrained problem failed. Refinement stagnates (kSingular) both when
// A x = b has no solution and when H is singular on null(A) with g outside its range (no
// minimiser, or none unique): only the first makes (QP) infeasible. A x = b alone is
// consistent exactly when the minimum-norm problem (H = I, g = 0) on the same A, b is solved.
QpStatus equality_failure(const SparseQp& problem, const EqualityQpResult& base) {
  if (base.status != EqualityQpStatus::kSingular) return QpStatus::kNumericalFailure;
  const int n = problem.variables();
  SparseMatrix identity(n, n);
  identity.setIdentity();
  const EqualityQpResult least_norm = EqualityQpSolver().solve(
      identity, problem.equality_matrix, Eigen::VectorXd::Zero(n), problem.equality_values);
  return least_norm.optimal() ? QpStatus::kNumericalFailure : QpStatus::kInfeasible;
}

}  // namespace

SparseDualActiveSetQp::SparseDualActiveSetQp(DualActiveSetOptions options)
    : options_(options), kkt_(EqualityQpOptions{}) {
  std::string why;
  if (!options_.valid(&why)) throw std::invalid_argument("DualActiveSetOptions: " + why);
}

void SparseDualActiveSetQp::set_up_rows() {
  const SparseQp& problem = problem_;
  const int m = static_cast<int>(problem.inequality_matrix.rows());
  rows_ = problem.inequality_matrix;
  row_scales_.setZero(m);
  for (int i = 0; i < m; ++i) {
    const double norm = rows_.row(i).norm();
    row_scales_[i] = norm > 0.0 ? 1.0 / norm : 0.0;
  }
  rows_ = row_scales_.asDiagonal() * rows_;
  columns_ = rows_;
  bounds_ = problem.inequality_values;  // an empty row keeps its bound: 0 ≤ h_i is what it says
  for (int i = 0; i < m; ++i)
    if (row_scales_[i] > 0.0) bounds_[i] *= row_scales_[i];
  active_.clear();
  is_active_.assign(static_cast<size_t>(m), 0);
  multipliers_.resize(0);
  factor_.resize(0, 0);
  iterations_ = 0;
}

QpResult SparseDualActiveSetQp::solve(const SparseQp& problem, const std::vector<int>& active_set_guess) {
  if (const std::string why = problem.invalid_reason(); !why.empty())
    throw std::invalid_argument("SparseDualActiveSetQp::solve: " + why);
  problem_ = problem;
  zero_values_.setZero(problem.equality_matrix.rows());
  hessian_norm_ = 0.0;
  for (int col = 0; col < problem.hessian.outerSize(); ++col) {
    double sum = 0.0;
    for (SparseMatrix::InnerIterator it(problem.hessian, col); it; ++it) sum += std::abs(it.value());
    hessian_norm_ = std::max(hessian_norm_, sum);
  }
  const EqualityQpResult base =
      kkt_.solve(problem.hessian, problem.equality_matrix, problem.linear_cost, problem.equality_values);
  kkt_status_ = base.status;
  kkt_message_ = base.message;
  kkt_failure_ = base.optimal() ? QpStatus::kOptimal : equality_failure(problem, base);
  if (base.status == EqualityQpStatus::kSingular)
    kkt_message_ += kkt_failure_ == QpStatus::kInfeasible
                        ? "; the equalities alone have no solution"
                        : "; the equalities alone are consistent, so H is singular on their null space "
                          "(no unique minimiser)";
  if (base.optimal()) {
    x0_ = base.primal.col(0);
    lambda0_ = base.multipliers.col(0);
  }
  return run(active_set_guess);
}

QpResult SparseDualActiveSetQp::solve_with(const SparseMatrix& rows, const Eigen::VectorXd& values,
                                           const std::vector<int>& active_set_guess) {
  if (kkt_status_ == EqualityQpStatus::kNotRun || rows.cols() != problem_.variables() ||
      rows.rows() != values.size() || !values.allFinite())
    throw std::invalid_argument("SparseDualActiveSetQp::solve_with: rows do not fit the last problem");
  problem_.inequality_matrix = rows;
  problem_.inequality_values = values;
  return run(active_set_guess);
}

QpResult SparseDualActiveSetQp::run(const std::vector<int>& active_set_guess) {
  set_up_rows();
  if (kkt_status_ != EqualityQpStatus::kOptimal) {
    x_.setZero(problem_.variables());
    lambda_.setZero(problem_.equality_matrix.rows());
    return finish(kkt_failure_, "the equality-constrained problem: " + kkt_message_);
  }
  x_ = x0_;
  lambda_ = lambda0_;  // λ of x₀; the final solve gives the optimum's
  start_from(active_set_guess);
  for (;;) {
    if (std::optional<QpResult> ended = add_violated_rows()) return std::move(*ended);
    if (!minimise_on_active_set())
      return finish(QpStatus::kNumericalFailure, "the final solve on the active set broke down");
    // The passes to full accuracy move x by the rounding the path accumulated: a multiplier
    // the path kept at (or near) zero may turn slightly negative — that row leaves — or an
    // inactive row may now be violated — it enters. The method goes on from there; the
    // point returned is the one the passes gave, with every row checked at it.
    Eigen::Index worst = 0;
    const bool dual_feasible =
        multipliers_.size() == 0 ||
        multipliers_.minCoeff(&worst) >= -1e-12 * (1.0 + multipliers_.lpNorm<Eigen::Infinity>());
    if (dual_feasible) {
      multipliers_ = multipliers_.cwiseMax(0.0);  // rounding of the passes, below 1e-12
      update_values();
      if (most_violated() == -1) break;
      continue;
    }
    if (iterations_ >= options_.max_iterations)
      return finish(QpStatus::kIterationLimit,
                    "stopped after " + std::to_string(iterations_) + " active-set changes");
    remove(static_cast<int>(worst));
    ++iterations_;
  }
  return finish(QpStatus::kOptimal, "no constraint violated; multipliers non-negative");
}

bool SparseDualActiveSetQp::direction(const std::vector<int>& rows, const Eigen::VectorXd& weights,
                                      Eigen::VectorXd& u) {
  scratch_.setZero(problem_.variables());
  for (size_t j = 0; j < rows.size(); ++j)
    for (decltype(rows_)::InnerIterator it(rows_, rows[j]); it; ++it)
      scratch_[it.col()] += weights[static_cast<Eigen::Index>(j)] * it.value();
  // K [u; ν] = [s; 0] is the minimum of ½uᵀHu − sᵀu subject to A u = 0.
  const double residual =
      kkt_.solve_again(-scratch_, zero_values_, u, direction_multipliers_, kDirectionTolerance);
  return std::isfinite(residual);
}

void SparseDualActiveSetQp::remove(int position) {
  const int q = static_cast<int>(active_.size());
  // Delete row `position` of L; rows below it then reach one column past the diagonal, which
  // Givens rotations on column pairs (i, i + 1) clear: L Lᵀ stays S without that row.
  for (int i = position; i + 1 < q; ++i) factor_.row(i).head(q) = factor_.row(i + 1).head(q);
  for (int i = position; i + 1 < q; ++i) {
    const double a = factor_(i, i), b = factor_(i, i + 1);
    const double radius = std::hypot(a, b);
    if (radius == 0.0) continue;
    const double c = a / radius, s = b / radius;
    for (int j = i; j + 1 < q; ++j) {
      const double left = factor_(j, i), right = factor_(j, i + 1);
      factor_(j, i) = c * left + s * right;
      factor_(j, i + 1) = -s * left + c * right;
    }
  }
  factor_.row(q - 1).head(q).setZero();
  factor_.col(q - 1).head(q).setZero();
  is_active_[active_[position]] = 0;
  active_.erase(active_.begin() + position);
  if (multipliers_.size() == q) {
    for (int j = position; j + 1 < q; ++j) multipliers_[j] = multipliers_[j + 1];
    multipliers_.conservativeResize(q - 1);
  }
}

bool SparseDualActiveSetQp::minimise_on_active_set() {
  const SparseQp& qp = problem_;
  const int q = static_cast<int>(active_.size());
  const auto lower = factor_.topLeftCorner(q, q).triangularView<Eigen::Lower>();
  if (multipliers_.size() != q) multipliers_.setZero(q);
  Eigen::VectorXd on_rows(q), stationarity, feasibility, dx, dlambda;
  // Newton passes on the KKT system of W from the current (x, λ, μ_W): μ_W += S⁻¹(G_W x − h_W),
  // then (x, λ) corrected by one solve with the residuals of stationarity and of A x = b as
  // right-hand side. The residuals are small, so the correction's error is small in absolute
  // terms — unlike a solve with the cost g + G_Wᵀμ_W, whose error scales with |μ|.
  double moved = std::numeric_limits<double>::infinity();  // ‖dx‖∞ of the last pass
  for (int pass = 0; pass < 6; ++pass) {
    for (int j = 0; j < q; ++j) on_rows[j] = rows_.row(active_[j]).dot(x_) - bounds_[active_[j]];
    const double scale = 1.0 + bounds_.lpNorm<Eigen::Infinity>() + x_.lpNorm<Eigen::Infinity>();
    if (moved <= 1e-14 * scale && (q == 0 || on_rows.lpNorm<Eigen::Infinity>() <= 1e-15 * scale)) break;
    if (q > 0) multipliers_ += lower.transpose().solve(lower.solve(on_rows));
    stationarity = -(qp.hessian * x_ + qp.linear_cost);
    if (qp.equality_matrix.rows() > 0) stationarity -= qp.equality_matrix.transpose() * lambda_;
    for (int j = 0; j < q; ++j)
      for (decltype(rows_)::InnerIterator it(rows_, active_[j]); it; ++it)
        stationarity[it.col()] -= multipliers_[j] * it.value();
    feasibility = qp.equality_values - qp.equality_matrix * x_;
    if (!std::isfinite(
            kkt_.solve_again(-stationarity, feasibility, dx, dlambda, EqualityQpOptions{}.tolerance)))
      return false;
    x_ += dx;
    lambda_ += dlambda;
    moved = dx.lpNorm<Eigen::Infinity>();
  }
  return true;
}

void SparseDualActiveSetQp::start_from(const std::vector<int>& guess) {
  Step step;
  for (int p : guess) {
    if (p < 0 || p >= static_cast<int>(is_active_.size()) || is_active_[p] || row_scales_[p] == 0.0) continue;
    if (schur_step(p, step) && step.independent) append(p, step);
  }
  if (active_.empty()) return;
  // Release the guesses whose multipliers are negative, most negative first, until the
  // minimum on the rest is dual feasible: the dual method needs that to start.
  for (;;) {
    minimise_on_active_set();
    Eigen::Index worst = 0;
    if (multipliers_.size() == 0 || multipliers_.minCoeff(&worst) >= 0.0) return;
    remove(static_cast<int>(worst));
    ++iterations_;
  }
}

void SparseDualActiveSetQp::update_values() { values_ = columns_ * x_ - bounds_; }

int SparseDualActiveSetQp::most_violated() const {
  int p = -1;
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(values_.size()); ++i) {
    if (is_active_[i]) continue;
    const double relative = values_[i] / (1.0 + std::abs(bounds_[i]));
    if (relative <= options_.feasibility_tolerance) continue;
    if (row_scales_[i] == 0.0) return -2;  // 0 ≤ h_i fails: no x satisfies this row
    if (relative > worst) {
      worst = relative;
      p = i;
    }
  }
  return p;
}

bool SparseDualActiveSetQp::schur_step(int p, Step& step) {
  if (!direction({p}, Eigen::VectorXd::Ones(1), step.u)) return false;
  const int q = static_cast<int>(active_.size());
  Eigen::VectorXd column(q);
  for (int j = 0; j < q; ++j) column[j] = rows_.row(active_[j]).dot(step.u);
  const auto lower = factor_.topLeftCorner(q, q).triangularView<Eigen::Lower>();
  step.y = lower.solve(column);
  step.r = lower.transpose().solve(step.y);
  // g_pᵀu and g_pᵀz as the quadratic forms uᵀHu and zᵀHz they equal (A u = A z = 0,
  // G_W z = 0): never negative, and rounding in u or z enters them squared, not linearly.
  const double reach = step.u.dot(problem_.hessian * step.u);
  step.curvature = 0.0;
  step.independent = false;
  if (!(reach > kPinned / std::max(hessian_norm_, kEpsilon))) return true;  // nothing moves g_pᵀx
  step.rows.assign(active_.begin(), active_.end());
  step.rows.push_back(p);
  Eigen::VectorXd weights(q + 1), on_active(q);
  // z = K⁻¹[g_p − G_Wᵀr; 0] must satisfy G_W z = G_W u_p − S r = 0. L carries the rounding of
  // every direction it was built from, so r is refined against S itself: G_W z is exactly
  // the residual of S r = G_W u_p, and r += L⁻ᵀL⁻¹(G_W z) corrects it (one more solve).
  const double column_size = column.lpNorm<Eigen::Infinity>();
  for (int pass = 0;; ++pass) {
    weights.head(q) = -step.r;
    weights[q] = 1.0;
    if (!direction(step.rows, weights, step.z)) return false;
    for (int j = 0; j < q; ++j) on_active[j] = rows_.row(active_[j]).dot(step.z);
    if (q == 0 || pass == 2 || on_active.lpNorm<Eigen::Infinity>() <= kOrthogonality * column_size) break;
    step.r += lower.transpose().solve(lower.solve(on_active));
  }
  step.z_multipliers = direction_multipliers_;
  step.curvature = step.z.dot(problem_.hessian * step.z);
  // Independent when the pivot is clear of zero and both of its forms agree: zᵀHz and
  // g_pᵀu_p − ‖y‖² are equal in exact arithmetic, and differ where S's factor has lost
  // the digits that tell a small pivot from a vanished one (many nearly parallel rows).
  const double difference = rows_.row(p).dot(step.u) - step.y.squaredNorm();
  step.independent = step.curvature > kDependence * reach &&
                     std::abs(difference - step.curvature) <= kAgreement * step.curvature;
  return true;
}

void SparseDualActiveSetQp::append(int p, const Step& step) {
  const int q = static_cast<int>(active_.size());
  if (factor_.rows() <= q) {
    Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(2 * q + 8, 2 * q + 8);
    grown.topLeftCorner(q, q) = factor_.topLeftCorner(q, q);
    factor_ = std::move(grown);
  }
  // The new row of L: [yᵀ  √(g_pᵀz)], since S's new column is G_W u_p = L y and its new
  // diagonal g_pᵀu_p = ‖y‖² + g_pᵀz.
  factor_.row(q).head(q) = step.y.transpose();
  factor_(q, q) = std::sqrt(step.curvature);
  active_.push_back(p);
  is_active_[p] = 1;
}

std::optional<QpResult> SparseDualActiveSetQp::add_violated_rows() {
  for (;;) {
    update_values();
    const int p = most_violated();
    if (p == -2) {
      QpResult result = finish(QpStatus::kInfeasible, "an inequality without variables cannot hold");
      for (int i = static_cast<int>(values_.size()) - 1; i >= 0; --i)  // the first such row
        if (row_scales_[i] == 0.0 && values_[i] > 0.0) result.infeasible_constraint = i;
      return result;
    }
    if (p < 0) return std::nullopt;
    if (std::optional<QpResult> ended = add_violated(p)) return ended;
  }
}

std::optional<QpResult> SparseDualActiveSetQp::add_violated(int p) {
  double added = 0.0;  // μ_p so far
  Step s;
  for (;;) {
    if (iterations_ >= options_.max_iterations)
      return finish(QpStatus::kIterationLimit,
                    "stopped after " + std::to_string(iterations_) + " active-set changes");
    if (!schur_step(p, s)) return finish(QpStatus::kNumericalFailure, "a KKT solve broke down");
    const int q = static_cast<int>(active_.size());
    const auto [partial, blocking] = detail::partial_step(multipliers_, s.r);  // t₁
    const double slack = rows_.row(p).dot(x_) - bounds_[p];
    const double full = s.independent ? slack / s.curvature : kInfinity;  // t₂
    const double step = std::min(partial, full);
    if (step == kInfinity)
      return detail::named_infeasible(finish(QpStatus::kInfeasible, detail::cannot_hold(p)), p);
    ++iterations_;
    if (s.independent) {
      x_ -= step * s.z;
      lambda_ -= step * s.z_multipliers;  // keeps H x + g + Aᵀλ + Gᵀμ = 0
    }
    multipliers_ -= step * s.r;
    added += step;
    if (full <= partial) {  // full step: p becomes active
      append(p, s);
      multipliers_.conservativeResize(q + 1);
      multipliers_[q] = added;
      if (options_.objective_limit < kInfinity) {
        const SparseQp& qp = problem_;
        const double bound = 0.5 * x_.dot(qp.hessian * x_) + qp.linear_cost.dot(x_);
        if (bound > options_.objective_limit)
          return finish(QpStatus::kObjectiveLimit, "a lower bound on the optimum passed the objective limit");
      }
      return std::nullopt;
    }
    remove(blocking);
  }
}

QpResult SparseDualActiveSetQp::finish(QpStatus status, std::string message) {
  const SparseQp& qp = problem_;
  QpResult result;
  result.status = status;
  result.message = std::move(message);
  result.iterations = iterations_;
  result.primal = x_;
  result.equality_multipliers = lambda_;
  const int inequalities = static_cast<int>(qp.inequality_matrix.rows());
  result.inequality_multipliers = Eigen::VectorXd::Zero(inequalities);
  for (size_t j = 0; j < active_.size() && j < static_cast<size_t>(multipliers_.size()); ++j)
    result.inequality_multipliers[active_[j]] =
        multipliers_[static_cast<Eigen::Index>(j)] * row_scales_[active_[j]];
  result.active_set = active_;
  detail::fill_residuals(qp, result);
  return result;
}

}  // namespace snapplan::solvers
