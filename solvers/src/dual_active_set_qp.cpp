#include "snapplan/solvers/dual_active_set_qp.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace snapplan::solvers {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
}  // namespace

std::string_view to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kNotRun:
      return "not_run";
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kIterationLimit:
      return "iteration_limit";
    case QpStatus::kNumericalFailure:
      return "numerical_failure";
    case QpStatus::kObjectiveLimit:
      return "objective_limit";
  }
  return "unknown";
}

std::string DenseQp::invalid_reason() const {
  const auto n = hessian.rows();
  if (hessian.cols() != n) return "hessian is not square";
  if (linear_cost.size() != n) return "linear_cost has the wrong size";
  if (equality_matrix.cols() != n && equality_matrix.rows() > 0)
    return "equality_matrix has the wrong number of columns";
  if (equality_values.size() != equality_matrix.rows()) return "equality_values has the wrong size";
  if (inequality_matrix.cols() != n && inequality_matrix.rows() > 0)
    return "inequality_matrix has the wrong number of columns";
  if (inequality_values.size() != inequality_matrix.rows()) return "inequality_values has the wrong size";
  if (!hessian.allFinite() || !linear_cost.allFinite() || !equality_matrix.allFinite() ||
      !equality_values.allFinite() || !inequality_matrix.allFinite() || !inequality_values.allFinite())
    return "non-finite numbers in the problem";
  if (!hessian.isApprox(hessian.transpose(), 1e-12)) return "hessian is not symmetric";
  return "";
}

bool DualActiveSetOptions::valid(std::string* why) const {
  if (max_iterations < 0) {
    if (why) *why = "max_iterations must be non-negative";
    return false;
  }
  if (!(feasibility_tolerance > 0.0) || !std::isfinite(feasibility_tolerance)) {
    if (why) *why = "feasibility_tolerance must be positive and finite";
    return false;
  }
  return true;
}

std::string QpResult::brief() const {
  std::ostringstream out;
  out << to_string(status) << ": " << message << " (objective " << objective << ", iterations " << iterations
      << ", active " << active_set.size() << ", stationarity " << stationarity_residual << ", primal "
      << primal_residual << ", complementarity " << complementarity_residual << ")";
  return out.str();
}

DualActiveSetQp::DualActiveSetQp(DualActiveSetOptions options) : options_(options) {
  std::string why;
  if (!options_.valid(&why)) throw std::invalid_argument("DualActiveSetOptions: " + why);
}

void DualActiveSetQp::set_up(const DenseQp& problem) {
  const std::string reason = problem.invalid_reason();
  if (!reason.empty()) throw std::invalid_argument("DualActiveSetQp: " + reason);
  problem_ = problem;
  setup_status_ = QpStatus::kOptimal;
  setup_message_.clear();
  const int n = problem.variables();
  const int equalities = static_cast<int>(problem.equality_matrix.rows());

  // 1. Null space of the equalities: A_eqᵀ P = Q R with column pivoting (rank-revealing).
  particular_ = Eigen::VectorXd::Zero(n);
  equality_order_.clear();
  int rank = 0;
  if (equalities > 0) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(problem.equality_matrix.transpose());
    qr.setThreshold(1e-12);
    rank = static_cast<int>(qr.rank());
    const Eigen::MatrixXd q = qr.householderQ();
    range_basis_ = q.leftCols(rank);
    null_basis_ = q.rightCols(n - rank);
    equality_r_ = qr.matrixR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>();
    for (int i = 0; i < equalities; ++i) equality_order_.push_back(qr.colsPermutation().indices()[i]);
    // x₀ = Q₁ R₁₁⁻ᵀ (Pᵀ b)₁: meets the basic equalities; the others must follow.
    Eigen::VectorXd basic_values(rank);
    for (int i = 0; i < rank; ++i) basic_values[i] = problem.equality_values[equality_order_[i]];
    particular_ = range_basis_ * equality_r_.transpose().triangularView<Eigen::Lower>().solve(basic_values);
    const Eigen::VectorXd residual = problem.equality_matrix * particular_ - problem.equality_values;
    const double scale =
        1.0 + problem.equality_values.lpNorm<Eigen::Infinity>() +
        problem.equality_matrix.lpNorm<Eigen::Infinity>() * particular_.lpNorm<Eigen::Infinity>();
    if (residual.lpNorm<Eigen::Infinity>() > 1e-9 * scale) {
      setup_status_ = QpStatus::kInfeasible;
      setup_message_ = "the equality constraints contradict each other (rank " + std::to_string(rank) +
                       " of " + std::to_string(equalities) + ", residual " +
                       std::to_string(residual.lpNorm<Eigen::Infinity>()) + ")";
    }
  } else {
    range_basis_.resize(n, 0);
    equality_r_.resize(0, 0);
    null_basis_ = Eigen::MatrixXd::Identity(n, n);
  }

  // 2. Reduced Hessian G = Q₂ᵀ H Q₂ = L Lᵀ, and J = L⁻ᵀ.
  const Eigen::MatrixXd reduced = null_basis_.transpose() * problem.hessian * null_basis_;
  const int ny = static_cast<int>(reduced.rows());
  Eigen::LLT<Eigen::MatrixXd> llt(reduced);
  const double hessian_scale = std::max(problem.hessian.lpNorm<Eigen::Infinity>(), 1e-300);
  if (llt.info() != Eigen::Success ||
      (ny > 0 && llt.matrixL().toDenseMatrix().diagonal().minCoeff() <= 1e-10 * std::sqrt(hessian_scale))) {
    if (setup_status_ == QpStatus::kOptimal) {
      setup_status_ = QpStatus::kNumericalFailure;
      setup_message_ =
          "the Hessian is not positive definite on the null space of the equalities: the minimiser is not "
          "unique";
    }
    cholesky_ = Eigen::MatrixXd::Identity(ny, ny);
  } else {
    cholesky_ = llt.matrixL();
  }
  reduced_linear_ = null_basis_.transpose() * (problem.hessian * particular_ + problem.linear_cost);
  objective_constant_ =
      0.5 * particular_.dot(problem.hessian * particular_) + problem.linear_cost.dot(particular_);
  initial_j_ = cholesky_.transpose().triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(ny, ny));
  initial_y_ = -(initial_j_ * (initial_j_.transpose() * reduced_linear_));
  base_inequalities_ = static_cast<int>(problem.inequality_matrix.rows());

  normals_.resize(0, ny);
  offsets_.resize(0);
  row_scales_.resize(0);
  append_reduced_inequalities(problem.inequality_matrix, problem.inequality_values);
  start_from({});
  ready_ = true;
}

void DualActiveSetQp::append_reduced_inequalities(const Eigen::MatrixXd& rows,
                                                  const Eigen::VectorXd& values) {
  const int ny = static_cast<int>(null_basis_.cols());
  const int old_count = static_cast<int>(normals_.rows());
  const int added = static_cast<int>(rows.rows());
  Eigen::MatrixXd normals(old_count + added, ny);
  Eigen::VectorXd offsets(old_count + added), scales(old_count + added);
  normals.topRows(old_count) = normals_;
  offsets.head(old_count) = offsets_;
  scales.head(old_count) = row_scales_;
  for (int i = 0; i < added; ++i) {
    // A x ≤ b  ⇔  N y ≥ c with N = −A Q₂, c = −(b − A x₀); rows scaled to unit norm.
    Eigen::RowVectorXd normal = -(rows.row(i) * null_basis_);
    double offset = -(values[i] - rows.row(i).dot(particular_));
    const double scale = normal.norm();
    if (scale > 0.0) {
      normal /= scale;
      offset /= scale;
    }
    normals.row(old_count + i) = normal;
    offsets[old_count + i] = offset;
    scales[old_count + i] = scale;
  }
  normals_ = std::move(normals);
  offsets_ = std::move(offsets);
  row_scales_ = std::move(scales);
}

bool DualActiveSetQp::add_to_active_set(int constraint) {
  const int ny = static_cast<int>(j_.rows());
  const int q = static_cast<int>(active_.size());
  if (q >= ny) return false;
  Eigen::VectorXd d = j_.transpose() * normals_.row(constraint).transpose();
  // Rotate d[q+1..] into d[q], applying the same rotations to the columns of J.
  for (int i = ny - 1; i > q; --i) {
    const double a = d[i - 1], b = d[i];
    if (b == 0.0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    d[i - 1] = h;
    d[i] = 0.0;
    const Eigen::VectorXd left = j_.col(i - 1), right = j_.col(i);
    j_.col(i - 1) = c * left + s * right;
    j_.col(i) = -s * left + c * right;
  }
  if (std::abs(d[q]) <= 1e3 * kEpsilon * d.norm()) return false;  // dependent on the active set
  r_.col(q).head(q + 1) = d.head(q + 1);
  active_.push_back(constraint);
  return true;
}

void DualActiveSetQp::drop_from_active_set(int position) {
  const int q = static_cast<int>(active_.size());
  active_.erase(active_.begin() + position);
  for (int col = position; col + 1 < q; ++col) r_.col(col) = r_.col(col + 1);
  r_.col(q - 1).setZero();
  // R is now upper Hessenberg from `position`: rotate rows (j, j+1) to restore it, and the
  // columns (j, j+1) of J alike.
  for (int j = position; j + 1 < q; ++j) {
    const double a = r_(j, j), b = r_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    for (int col = j; col + 1 < q; ++col) {
      const double top = r_(j, col), bottom = r_(j + 1, col);
      r_(j, col) = c * top + s * bottom;
      r_(j + 1, col) = -s * top + c * bottom;
    }
    r_(j + 1, j) = 0.0;
    const Eigen::VectorXd left = j_.col(j), right = j_.col(j + 1);
    j_.col(j) = c * left + s * right;
    j_.col(j + 1) = -s * left + c * right;
  }
}

void DualActiveSetQp::solve_on_active_set() {
  // With y = J w: ½‖w‖² + (Jᵀd)ᵀw subject to Rᵀ w₁ = c_A (JᵀN_Aᵀ = [R; 0]).
  const int ny = static_cast<int>(j_.rows());
  const int q = static_cast<int>(active_.size());
  const Eigen::VectorXd jd = j_.transpose() * reduced_linear_;
  Eigen::VectorXd w(ny);
  Eigen::VectorXd active_offsets(q);
  for (int i = 0; i < q; ++i) active_offsets[i] = offsets_[active_[i]];
  const auto r = r_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
  w.head(q) = r.transpose().solve(active_offsets);
  w.tail(ny - q) = -jd.tail(ny - q);
  y_ = j_ * w;
  multipliers_ = r.solve(w.head(q) + jd.head(q));  // G y + d = N_Aᵀ u
}

QpResult DualActiveSetQp::solve(const DenseQp& problem, const std::vector<int>& active_set_guess) {
  set_up(problem);
  iterations_ = 0;
  if (setup_status_ != QpStatus::kOptimal) return finish(setup_status_, setup_message_);
  start_from(active_set_guess);
  return iterate();
}

QpResult DualActiveSetQp::solve_with(const Eigen::MatrixXd& rows, const Eigen::VectorXd& values,
                                     const std::vector<int>& active_set_guess) {
  if (!ready_) throw std::logic_error("DualActiveSetQp::solve_with before solve");
  const int base = base_inequalities_;
  problem_.inequality_matrix.conservativeResize(base, Eigen::NoChange);
  problem_.inequality_values.conservativeResize(base);
  normals_.conservativeResize(base, Eigen::NoChange);
  offsets_.conservativeResize(base);
  row_scales_.conservativeResize(base);
  add_inequalities(rows, values);
  iterations_ = 0;
  if (setup_status_ != QpStatus::kOptimal) return finish(setup_status_, setup_message_);
  start_from(active_set_guess);
  return iterate();
}

void DualActiveSetQp::start_from(const std::vector<int>& active_set_guess) {
  j_ = initial_j_;
  r_ = Eigen::MatrixXd::Zero(j_.rows(), j_.rows());
  active_.clear();
  multipliers_.resize(0);
  y_ = initial_y_;
  if (!active_set_guess.empty()) {
    const int count = static_cast<int>(normals_.rows());
    for (int constraint : active_set_guess) {
      if (constraint < 0 || constraint >= count)
        throw std::invalid_argument("DualActiveSetQp: active-set guess names inequality " +
                                    std::to_string(constraint) + " of " + std::to_string(count));
      if (row_scales_[constraint] > 0.0) add_to_active_set(constraint);
    }
    // Release guessed constraints with negative multipliers until the point is dual feasible.
    for (solve_on_active_set(); multipliers_.size() > 0 && multipliers_.minCoeff() < 0.0;
         solve_on_active_set()) {
      Eigen::Index worst;
      multipliers_.minCoeff(&worst);
      drop_from_active_set(static_cast<int>(worst));
    }
  }
}

void DualActiveSetQp::add_inequalities(const Eigen::MatrixXd& rows, const Eigen::VectorXd& values) {
  if (!ready_) throw std::logic_error("DualActiveSetQp::add_inequalities before solve");
  if (rows.rows() != values.size() || (rows.rows() > 0 && rows.cols() != problem_.variables()) ||
      !rows.allFinite() || !values.allFinite())
    throw std::invalid_argument("DualActiveSetQp::add_inequalities: wrong dimensions or non-finite numbers");
  Eigen::MatrixXd matrix(problem_.inequality_matrix.rows() + rows.rows(), problem_.variables());
  matrix << problem_.inequality_matrix, rows;
  Eigen::VectorXd rhs(problem_.inequality_values.size() + values.size());
  rhs << problem_.inequality_values, values;
  problem_.inequality_matrix = std::move(matrix);
  problem_.inequality_values = std::move(rhs);
  append_reduced_inequalities(rows, values);
}

QpResult DualActiveSetQp::resume() {
  if (!ready_) throw std::logic_error("DualActiveSetQp::resume before solve");
  iterations_ = 0;
  if (setup_status_ != QpStatus::kOptimal) return finish(setup_status_, setup_message_);
  return iterate();
}

QpResult DualActiveSetQp::iterate() {
  std::vector<char> is_active(normals_.rows(), 0);
  for (;;) {
    std::fill(is_active.begin(), is_active.end(), 0);
    for (int a : active_) is_active[a] = 1;
    int empty_row = -1;
    const int p = most_violated(is_active, empty_row);
    if (empty_row >= 0) {  // 0 ≥ c with c > 0: no x satisfies this row
      QpResult result = finish(QpStatus::kInfeasible, "inequality " + std::to_string(empty_row) +
                                                          " has no variables left and cannot hold");
      result.infeasible_constraint = empty_row;
      return result;
    }
    if (p < 0) return finish(QpStatus::kOptimal, "no constraint violated; multipliers non-negative");
    if (std::optional<QpResult> ended = add_violated(p)) return std::move(*ended);
  }
}

int DualActiveSetQp::most_violated(const std::vector<char>& is_active, int& empty_row) const {
  int p = -1;
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(normals_.rows()); ++i) {
    if (is_active[i]) continue;
    const double slack = normals_.row(i).dot(y_) - offsets_[i];
    const double threshold = -options_.feasibility_tolerance * (1.0 + std::abs(offsets_[i]));
    if (row_scales_[i] == 0.0) {
      if (slack < threshold) {
        empty_row = i;
        return -1;
      }
      continue;
    }
    if (slack < threshold && slack / (1.0 + std::abs(offsets_[i])) < worst) {
      worst = slack / (1.0 + std::abs(offsets_[i]));
      p = i;
    }
  }
  return p;
}

std::optional<QpResult> DualActiveSetQp::add_violated(int p) {
  const int ny = static_cast<int>(j_.rows());
  Eigen::VectorXd u(multipliers_.size() + 1);
  u << multipliers_, 0.0;
  double slack = normals_.row(p).dot(y_) - offsets_[p];
  for (;;) {
    if (iterations_ >= options_.max_iterations)
      return finish(QpStatus::kIterationLimit,
                    "stopped after " + std::to_string(iterations_) + " active-set changes");
    const int q = static_cast<int>(active_.size());
    const Eigen::VectorXd d = j_.transpose() * normals_.row(p).transpose();
    const Eigen::VectorXd z = j_.rightCols(ny - q) * d.tail(ny - q);  // primal direction
    const Eigen::VectorXd r = r_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(d.head(q));
    const auto [partial, blocking] = detail::partial_step(u.head(q), r);  // t₁
    const double curvature = d.tail(ny - q).squaredNorm();                // zᵀ n_p
    const double full = curvature > 1e3 * kEpsilon * d.squaredNorm() ? -slack / curvature : kInfinity;  // t₂
    const double step = std::min(partial, full);
    if (step == kInfinity)
      return detail::named_infeasible(finish(QpStatus::kInfeasible, detail::cannot_hold(p)), p);
    u.head(q) -= step * r;
    u[q] += step;
    ++iterations_;
    if (full == kInfinity) {  // a step in the dual space only
      u = (Eigen::VectorXd(q) << u.head(blocking), u.segment(blocking + 1, q - blocking)).finished();
      drop_from_active_set(blocking);
      continue;
    }
    y_ += step * z;
    if (full <= partial) {  // full step: p becomes active
      if (!add_to_active_set(p))
        return finish(QpStatus::kNumericalFailure, "inequality " + std::to_string(p) + " became dependent");
      multipliers_ = u;
      if (options_.objective_limit < kInfinity) {
        const double bound = objective_constant_ +
                             0.5 * (cholesky_.transpose().triangularView<Eigen::Upper>() * y_).squaredNorm() +
                             reduced_linear_.dot(y_);
        if (bound > options_.objective_limit)
          return finish(QpStatus::kObjectiveLimit, "a lower bound on the optimum passed the objective limit");
      }
      return std::nullopt;
    }
    u = (Eigen::VectorXd(q) << u.head(blocking), u.segment(blocking + 1, q - blocking)).finished();
    drop_from_active_set(blocking);
    slack = normals_.row(p).dot(y_) - offsets_[p];
  }
}

QpResult DualActiveSetQp::finish(QpStatus status, std::string message) {
  QpResult result;
  result.status = status;
  result.message = std::move(message);
  result.iterations = iterations_;
  const DenseQp& qp = problem_;
  const int inequalities = static_cast<int>(qp.inequality_matrix.rows());
  const int equalities = static_cast<int>(qp.equality_matrix.rows());
  result.primal = particular_ + null_basis_ * y_;
  result.inequality_multipliers = Eigen::VectorXd::Zero(inequalities);
  for (size_t i = 0; i < active_.size() && i < static_cast<size_t>(multipliers_.size()); ++i)
    result.inequality_multipliers[active_[i]] = multipliers_[i] / row_scales_[active_[i]];
  result.active_set = active_;
  Eigen::VectorXd gradient = qp.hessian * result.primal + qp.linear_cost;
  if (inequalities > 0) gradient += qp.inequality_matrix.transpose() * result.inequality_multipliers;
  // λ from A_eqᵀ λ = −gradient on the basic equalities (redundant ones get 0).
  result.equality_multipliers = Eigen::VectorXd::Zero(equalities);
  const int rank = static_cast<int>(range_basis_.cols());
  if (rank > 0) {
    const Eigen::VectorXd basic =
        equality_r_.triangularView<Eigen::Upper>().solve(-(range_basis_.transpose() * gradient));
    for (int i = 0; i < rank; ++i) result.equality_multipliers[equality_order_[i]] = basic[i];
  }
  detail::fill_residuals(qp, result);
  return result;
}

}  // namespace snapplan::solvers
