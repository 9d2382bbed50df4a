#include "snapplan/planner/formulation/joint_position_qp.h"

#include "snapplan/planner/formulation/inequality_constraints.h"
#include "snapplan/planner/polynomial/bernstein.h"
#include "snapplan/solvers/sparse_dual_active_set_qp.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <sstream>

namespace snapplan::planner {

namespace {

// The breakpoints of family f: its list, or the whole segment.
std::vector<double> breakpoints_of(const ConstraintIntervals& intervals, size_t family) {
  if (family < intervals.size() && intervals[family].size() >= 2) return intervals[family];
  return {0.0, 1.0};
}

}  // namespace

JointPositionQp::JointPositionQp(const Vehicle& vehicle, size_t index, const Basis& basis,
                                 const NondimensionalFrame& frame, const ConstraintIntervals& intervals,
                                 const EnabledFamilies& enabled)
    : legendre_(LegendreBasis::get(basis.coefficients, basis.minimize_derivative)), frame_(frame) {
  const auto& keyframes = vehicle.keyframes;
  for (const Keyframe& keyframe : keyframes) knots_.push_back(keyframe.time);
  const int n = basis.coefficients;
  block_ = static_cast<int>(frame.durations.size()) * n;
  // Built sparse: the dense form of a long problem would not fit.
  std::vector<Eigen::Triplet<double, int>> hessian_entries, equality_entries, inequality_entries;
  Eigen::VectorXd equality_values(0);
  int equalities = 0;
  for (int a = 0; a < 3; ++a) {
    axes_.emplace_back(legendre_, frame.durations, fixed_pattern(keyframes, a));
    const MinSnapProblem& axis = axes_.back();
    for (int col = 0; col < axis.hessian().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.hessian(), col); it; ++it)
        hessian_entries.emplace_back(a * block_ + static_cast<int>(it.row()), a * block_ + col, it.value());
    for (int col = 0; col < axis.constraint_matrix().outerSize(); ++col)
      for (solvers::SparseMatrix::InnerIterator it(axis.constraint_matrix(), col); it; ++it)
        equality_entries.emplace_back(equalities + static_cast<int>(it.row()), a * block_ + col, it.value());
    equality_values.conservativeResize(equalities + axis.constraint_count());
    equality_values.tail(axis.constraint_count()) = axis.constraint_values(frame.fixed_values(keyframes, a));
    equalities += axis.constraint_count();
  }
  std::vector<double> values;
  auto add_row = [&](const Row& row, int segment, int derivative, std::string description) {
    const int number = static_cast<int>(values.size());
    for (const auto& [column, value] : row.entries) inequality_entries.emplace_back(number, column, value);
    descriptions_.push_back(std::move(description));
    rows_.push_back({segment, derivative});
    values.push_back(row.bound);
  };
  const std::vector<PointConstraint> families = point_constraints(vehicle, index);
  intervals_.assign(families.size(), {});
  for (size_t f = 0; f < families.size(); ++f) {
    const PointConstraint& family = families[f];
    const bool left_out = !enabled.empty() && !enabled[f];  // its intervals kept all the same
    if (left_out && family.guarantee == Guarantee::kContinuous) intervals_[f] = breakpoints_of(intervals, f);
    if (left_out) continue;
    const int w = family.segment;
    const double t0 = keyframes[w].time, t1 = keyframes[w + 1].time;
    if (family.guarantee == Guarantee::kSamples) {
      int sample = 0;
      for (double t : constraint_sample_times(t0, t1, family.samples)) {
        row_keys_.emplace_back(static_cast<int>(f), sample++, -1.0, 0);
        std::ostringstream description;
        description << family.source << " (" << family.side << ") at t = " << t << " s";
        add_row(point_row(w, t, family.derivative, family.weights, family.bound), w, family.derivative,
                description.str());
      }
      continue;
    }
    intervals_[f] = breakpoints_of(intervals, f);
    for (size_t i = 0; i + 1 < intervals_[f].size(); ++i) {
      const double u0 = intervals_[f][i], u1 = intervals_[f][i + 1];
      const std::vector<Row> control =
          control_point_rows(w, u0, u1, family.derivative, family.weights, family.bound);
      interval_rows_.push_back({static_cast<int>(f), w, u0, u1, static_cast<int>(values.size()),
                                static_cast<int>(control.size())});
      std::ostringstream description;
      description << family.source << " (" << family.side << ") on t in [" << t0 + u0 * (t1 - t0) << ", "
                  << t0 + u1 * (t1 - t0) << "] s";
      for (size_t k = 0; k < control.size(); ++k) {
        row_keys_.emplace_back(static_cast<int>(f), u0, u1, static_cast<int>(k));
        add_row(control[k], w, family.derivative, description.str());
      }
    }
  }
  qp_.hessian.resize(3 * block_, 3 * block_);
  qp_.hessian.setFromTriplets(hessian_entries.begin(), hessian_entries.end());
  qp_.linear_cost = Eigen::VectorXd::Zero(3 * block_);
  qp_.equality_matrix.resize(equalities, 3 * block_);
  qp_.equality_matrix.setFromTriplets(equality_entries.begin(), equality_entries.end());
  qp_.equality_values = equality_values;
  qp_.inequality_matrix.resize(static_cast<int>(values.size()), 3 * block_);
  qp_.inequality_matrix.setFromTriplets(inequality_entries.begin(), inequality_entries.end());
  qp_.inequality_values =
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

JointPositionQp::Row JointPositionQp::point_row(int segment, double time, int derivative,
                                                const std::array<double, 3>& weights, double bound) const {
  const int n = legendre_->coefficients();
  const double local = (time - knots_[segment]) / frame_.time_unit;
  const Eigen::RowVectorXd basis_row = legendre_->row(local, frame_.durations[segment], derivative);
  Row row;
  row.bound = bound;
  for (int a = 0; a < 3; ++a) {
    if (weights[a] == 0.0) continue;
    const AxisScaling& scaling = frame_.axes[a];
    const double factor = weights[a] * scaling.scale * integer_power(frame_.time_unit, -derivative);
    for (int i = 0; i < n; ++i)
      if (basis_row[i] != 0.0) row.entries.emplace_back(a * block_ + segment * n + i, factor * basis_row[i]);
    if (derivative == 0) row.bound -= weights[a] * scaling.shift;
  }
  return row;
}

std::vector<JointPositionQp::Row> JointPositionQp::control_point_rows(int segment, double u0, double u1,
                                                                      int derivative,
                                                                      const std::array<double, 3>& weights,
                                                                      double bound) const {
  const int n = legendre_->coefficients();
  const int degree = n - 1 - derivative;
  if (degree < 0) return {};  // the quantity is identically zero: nothing to bound
  const std::vector<double>& nodes = interpolation_nodes(degree);
  const Eigen::MatrixXd& to_bernstein = values_to_bernstein(degree);
  const double t0 = knots_[segment], span = knots_[segment + 1] - knots_[segment];
  // Dense over the segment's 3 n columns: the point rows leave out zero basis values.
  Eigen::MatrixXd values(degree + 1, 3 * n);
  double shifted_bound = bound;
  for (int j = 0; j <= degree; ++j) {
    const Row row = point_row(segment, t0 + span * (u0 + (u1 - u0) * nodes[j]), derivative, weights, bound);
    values.row(j).setZero();
    for (const auto& [column, value] : row.entries) {
      const int axis = column / block_, local = column % block_ - segment * n;
      values(j, axis * n + local) += value;
    }
    shifted_bound = row.bound;  // the same at every node: the shift is constant
  }
  const Eigen::MatrixXd control = to_bernstein * values;
  std::vector<Row> rows(degree + 1);
  for (int k = 0; k <= degree; ++k) {
    rows[k].bound = shifted_bound;
    for (int c = 0; c < 3 * n; ++c)
      if (control(k, c) != 0.0)
        rows[k].entries.emplace_back((c / n) * block_ + segment * n + c % n, control(k, c));
  }
  return rows;
}

bool JointPositionQp::refine(const Eigen::VectorXd& primal, double tolerance,
                             ConstraintIntervals& intervals) const {
  const Eigen::VectorXd excess = qp_.inequality_matrix * primal - qp_.inequality_values;
  intervals = intervals_;
  std::vector<std::vector<double>> middles(intervals_.size());
  for (const IntervalRows& rows : interval_rows_) {
    const Eigen::VectorXd control = excess.segment(rows.first, rows.count);
    const double scale = 1.0 + qp_.inequality_values.segment(rows.first, rows.count).cwiseAbs().maxCoeff();
    if (control.maxCoeff() < -1e-9 * scale) continue;  // the hull does not bind here
    // A binding interior control point k whose curve, at its Greville point k/N, is more
    // than `tolerance` below the bound: the hull, not the constraint, holds the plan there.
    // (End control points are the curve's own values: binding there is the constraint.)
    const BernsteinPolynomial curve(control);
    const int degree = curve.degree();
    for (int k = 1; k < degree; ++k)
      if (control[k] >= -1e-9 * scale && curve(static_cast<double>(k) / degree) < -tolerance) {
        middles[rows.family].push_back(0.5 * (rows.u0 + rows.u1));
        break;
      }
  }
  bool split = false;
  for (size_t f = 0; f < intervals.size(); ++f) {
    if (middles[f].empty()) continue;
    split = true;
    intervals[f].insert(intervals[f].end(), middles[f].begin(), middles[f].end());
    std::sort(intervals[f].begin(), intervals[f].end());
  }
  return split;
}

std::vector<int> JointPositionQp::carried_rows(const JointPositionQp& earlier,
                                               const std::vector<int>& active) const {
  std::map<std::tuple<int, double, double, int>, int> index;
  for (size_t r = 0; r < row_keys_.size(); ++r) index.emplace(row_keys_[r], static_cast<int>(r));
  std::vector<int> carried;
  for (int row : active) {
    const auto& key = earlier.row_keys_.at(row);
    if (const auto found = index.find(key); found != index.end()) {
      carried.push_back(found->second);
      continue;
    }
    // Split at its middle: control point k of degree N sits at Greville k/N of the interval,
    // which is 2k/N of the left half or (2k − N)/N of the right one.
    const auto [family, u0, u1, k] = key;
    const double middle = 0.5 * (u0 + u1);
    const int degree = earlier.interval_degree(family);
    if (2 * k <= degree)
      if (const auto left = index.find({family, u0, middle, 2 * k}); left != index.end())
        carried.push_back(left->second);
    if (2 * k >= degree)
      if (const auto right = index.find({family, middle, u1, 2 * k - degree}); right != index.end())
        carried.push_back(right->second);
  }
  std::sort(carried.begin(), carried.end());
  carried.erase(std::unique(carried.begin(), carried.end()), carried.end());
  return carried;
}

int JointPositionQp::interval_degree(int family) const {
  for (const IntervalRows& rows : interval_rows_)
    if (rows.family == family) return rows.count - 1;
  return 0;
}

int JointPositionQp::rows_with(const ConstraintIntervals& intervals) const {
  int rows = static_cast<int>(qp_.inequality_values.size());
  std::vector<int> per_interval(intervals_.size(), 0);
  for (const IntervalRows& r : interval_rows_) rows -= r.count, per_interval[r.family] = r.count;
  for (size_t f = 0; f < intervals_.size(); ++f)
    if (per_interval[f] > 0)
      rows += per_interval[f] * static_cast<int>(breakpoints_of(intervals, f).size() - 1);
  return rows;
}

void JointPositionQp::split_all(ConstraintIntervals& intervals) const {
  intervals = intervals_;
  for (const IntervalRows& rows : interval_rows_) intervals[rows.family].push_back(0.5 * (rows.u0 + rows.u1));
  for (std::vector<double>& breakpoints : intervals) std::sort(breakpoints.begin(), breakpoints.end());
}

std::optional<double> JointPositionQp::certified_excess(const Eigen::VectorXd& primal) const {
  if (interval_rows_.empty()) return std::nullopt;
  const Eigen::VectorXd excess = qp_.inequality_matrix * primal - qp_.inequality_values;
  double worst = -std::numeric_limits<double>::infinity();
  for (const IntervalRows& rows : interval_rows_)
    worst = std::max(worst, excess.segment(rows.first, rows.count).maxCoeff());
  return worst;
}

JointPositionQp::LeftOutCheck JointPositionQp::check_left_out(const std::vector<PointConstraint>& families,
                                                              const EnabledFamilies& enabled,
                                                              const Eigen::VectorXd& primal) const {
  const int n = legendre_->coefficients();
  // The real d-th derivative (3 axes) at `times` on segment w: one evaluation per time, shared
  // by every family of that segment, derivative and interval.
  std::map<std::tuple<int, int, double, double>, Eigen::Matrix3Xd> values;
  auto values_at = [&](int w, int derivative, double u0, double u1, const std::vector<double>& fractions) {
    auto [it, added] = values.try_emplace({w, derivative, u0, u1});
    if (!added) return it->second;
    Eigen::Matrix3Xd& v = it->second;
    v.resize(3, static_cast<Eigen::Index>(fractions.size()));
    const double span = knots_[w + 1] - knots_[w];
    for (size_t j = 0; j < fractions.size(); ++j) {
      const double local = span * (u0 + (u1 - u0) * fractions[j]) / frame_.time_unit;
      const Eigen::RowVectorXd row = legendre_->row(local, frame_.durations[w], derivative);
      for (int a = 0; a < 3; ++a) {
        const AxisScaling& scaling = frame_.axes[a];
        v(a, static_cast<Eigen::Index>(j)) = scaling.scale * integer_power(frame_.time_unit, -derivative) *
                                                 row.dot(primal.segment(a * block_ + w * n, n)) +
                                             (derivative == 0 ? scaling.shift : 0.0);
      }
    }
    return it->second;
  };
  LeftOutCheck check;
  for (size_t f = 0; f < families.size(); ++f) {
    if (enabled.empty() || enabled[f]) continue;
    const PointConstraint& family = families[f];
    const Eigen::Vector3d weights(family.weights.data());
    const double tolerance = 1e-9 * (1.0 + std::abs(family.bound));
    double worst = -std::numeric_limits<double>::infinity();
    if (family.guarantee == Guarantee::kSamples) {
      std::vector<double> fractions;
      for (int j = 1; j <= family.samples; ++j) fractions.push_back(j / (family.samples + 1.0));
      worst = (weights.transpose() * values_at(family.segment, family.derivative, 0.0, 1.0, fractions))
                  .maxCoeff() -
              family.bound;
    } else {
      const int degree = n - 1 - family.derivative;
      if (degree < 0) continue;
      const std::vector<double> breakpoints = breakpoints_of(intervals_, f);
      for (size_t i = 0; i + 1 < breakpoints.size(); ++i) {
        const Eigen::VectorXd at_nodes =
            (weights.transpose() * values_at(family.segment, family.derivative, breakpoints[i],
                                             breakpoints[i + 1], interpolation_nodes(degree)))
                .transpose();
        worst = std::max(worst, (values_to_bernstein(degree) * at_nodes).maxCoeff() - family.bound);
      }
      check.continuous_excess = std::max(check.continuous_excess, worst);
    }
    if (worst > tolerance) check.violated.push_back(static_cast<int>(f));
  }
  return check;
}

JointPositionQp::PositionRow JointPositionQp::position_row(int segment, double time) const {
  const int n = legendre_->coefficients();
  PositionRow row;
  row.basis = legendre_->row((time - knots_[segment]) / frame_.time_unit, frame_.durations[segment], 0);
  for (int a = 0; a < 3; ++a) {
    row.first[a] = a * block_ + segment * n;
    row.scale[a] = frame_.axes[a].scale;
    row.shift[a] = frame_.axes[a].shift;
  }
  return row;
}

std::vector<JointPositionQp::PositionRow> JointPositionQp::control_point_positions(int segment, double t0,
                                                                                   double t1) const {
  const int degree = legendre_->coefficients() - 1;
  const std::vector<double>& nodes = interpolation_nodes(degree);
  const Eigen::MatrixXd& to_bernstein = values_to_bernstein(degree);
  Eigen::MatrixXd values(degree + 1, degree + 1);  // basis rows at the nodes
  for (int j = 0; j <= degree; ++j) values.row(j) = position_row(segment, t0 + nodes[j] * (t1 - t0)).basis;
  const Eigen::MatrixXd control = to_bernstein * values;
  // The map reproduces constants (its rows sum to one), so the shift stays the shift.
  std::vector<PositionRow> points(degree + 1, position_row(segment, t0));
  for (int k = 0; k <= degree; ++k) points[k].basis = control.row(k);
  return points;
}

Eigen::Vector3d JointPositionQp::PositionRow::at(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::Vector3d p;
  for (int a = 0; a < 3; ++a) p[a] = scale[a] * basis.dot(x.segment(first[a], basis.size())) + shift[a];
  return p;
}

double JointPositionQp::PositionRow::add_to(Eigen::Ref<Eigen::RowVectorXd> row, int offset,
                                            const Eigen::Vector3d& direction, double weight) const {
  double constant = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0.0) continue;
    row.segment(offset + first[a], basis.size()) += weight * direction[a] * scale[a] * basis;
    constant += weight * direction[a] * shift[a];
  }
  return constant;
}

Eigen::RowVectorXd JointPositionQp::Row::dense(int variables) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(variables);
  for (const auto& [column, value] : entries) row[column] += value;
  return row;
}

solvers::QpResult JointPositionQp::solve(QpBackend backend, const std::vector<int>& active_set_guess) const {
  if (backend == QpBackend::kIpopt) return solvers::solve_with_ipopt(qp_);
  return solvers::SparseDualActiveSetQp().solve(qp_, active_set_guess);
}

double JointPositionQp::nondimensional_cost(const Eigen::VectorXd& primal) const {
  return 0.5 * primal.dot(qp_.hessian * primal);
}

Eigen::VectorXd JointPositionQp::duration_gradient(const solvers::QpResult& optimum) const {
  const Eigen::VectorXd& x = optimum.primal;
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(axes_.front().segment_count()));
  int equality = 0;
  for (int a = 0; a < 3; ++a) {
    const MinSnapProblem& axis = axes_[a];
    gradient += axis.duration_gradient(x.segment(a * block_, block_), optimum.equality_multipliers.segment(
                                                                          equality, axis.constraint_count()));
    equality += axis.constraint_count();
  }
  const LegendreBasis& basis = axes_.front().basis();
  const int n = basis.coefficients();
  const std::vector<double>& durations = axes_.front().durations();
  const solvers::SparseMatrix& rows = qp_.inequality_matrix;
  for (int col = 0; col < rows.outerSize(); ++col)
    for (solvers::SparseMatrix::InnerIterator it(rows, col); it; ++it) {
      const double multiplier = optimum.inequality_multipliers[it.row()];
      if (multiplier == 0.0) continue;
      const SampleRow& row = rows_[it.row()];
      const int power = basis.duration_power(col % n) - row.derivative;
      gradient[row.segment] += multiplier * it.value() * x[col] * power / durations[row.segment];
    }
  return gradient;
}

RefinedSolve solve_refined(const Vehicle& vehicle, size_t index, const Basis& basis,
                           const NondimensionalFrame& frame, QpBackend backend,
                           const RefinementOptions& options, const std::vector<int>& active_set_guess) {
  const auto start = std::chrono::steady_clock::now();
  // Motion-limit families start left out (see the header); the others are all in.
  const std::vector<PointConstraint> families = point_constraints(vehicle, index);
  EnabledFamilies enabled;
  if (std::any_of(families.begin(), families.end(),
                  [](const PointConstraint& f) { return f.kind == ConstraintKind::kMotionLimit; }))
    for (const PointConstraint& family : families)
      enabled.push_back(family.kind != ConstraintKind::kMotionLimit);
  RefinedSolve solved{
      JointPositionQp(vehicle, index, basis, frame, {}, enabled), {}, 0, 0, 0.0, false, 0, {}};
  solved.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Every round has the same Hessian and equalities: our solver keeps their factorisation and
  // takes each round's rows anew (solve_with), warm-started from the rows carried over.
  const bool ours = backend != QpBackend::kIpopt;
  solvers::SparseDualActiveSetQp solver;
  if (ours) {
    solvers::SparseQp base = solved.qp.qp();
    base.inequality_matrix.resize(0, base.variables());
    base.inequality_values.resize(0);
    solver.solve(base);
  }
  auto solve = [&](const std::vector<int>& guess) {
    const solvers::SparseQp& qp = solved.qp.qp();
    return ours ? solver.solve_with(qp.inequality_matrix, qp.inequality_values, guess)
                : solved.qp.solve(backend, guess);
  };
  auto rebuild = [&](const ConstraintIntervals& intervals) {
    const auto built = std::chrono::steady_clock::now();
    JointPositionQp next(vehicle, index, basis, frame, intervals, enabled);
    solved.build_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - built).count();
    const std::vector<int> guess =
        solved.result.optimal() ? next.carried_rows(solved.qp, solved.result.active_set) : std::vector<int>{};
    solved.qp = std::move(next);
    solved.result = solve(guess);
    solved.iterations += solved.result.iterations;
  };
  solved.result = solve(active_set_guess);
  solved.iterations = solved.result.iterations;
  while (!(options.interrupted && options.interrupted())) {
    if (solved.result.optimal()) {
      const JointPositionQp::LeftOutCheck left_out =
          solved.qp.check_left_out(families, enabled, solved.result.primal);
      if (!left_out.violated.empty()) {
        for (int family : left_out.violated) enabled[family] = 1;
        ++solved.lazy_passes;
        rebuild(solved.qp.intervals());
        continue;
      }
      const auto taken = solved.qp.certified_excess(solved.result.primal);
      if (taken || left_out.continuous_excess > -std::numeric_limits<double>::infinity())
        solved.all_families_excess =
            std::max(taken.value_or(left_out.continuous_excess), left_out.continuous_excess);
    }
    if (solved.rounds >= options.rounds || solved.qp.interval_rows().empty()) break;
    ConstraintIntervals next;
    if (solved.result.status == solvers::QpStatus::kInfeasible)
      solved.qp.split_all(next);
    else if (!solved.result.optimal() || !solved.qp.refine(solved.result.primal, options.tolerance, next))
      break;
    if (solved.qp.rows_with(next) > options.max_rows) {
      solved.row_limited = true;
      break;
    }
    ++solved.rounds;
    solved.all_families_excess.reset();
    rebuild(next);
  }
  return solved;
}

}  // namespace snapplan::planner
