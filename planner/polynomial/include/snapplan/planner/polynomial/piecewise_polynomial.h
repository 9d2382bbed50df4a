#pragma once
// A scalar piecewise polynomial in the Legendre basis of legendre_basis.h: knots
// t_0 < t_1 < … < t_m and, per segment w = 0..m−1, the n coefficients of (B) on [t_w, t_{w+1}].
//
// Evaluation at a knot uses the segment that starts there (right-continuous), except at
// t_m, which belongs to the last segment; times outside [t_0, t_m] are an error.
#include "snapplan/planner/polynomial/legendre_basis.h"

#include <Eigen/Dense>

#include <memory>
#include <vector>

namespace snapplan::planner {

class PiecewisePolynomial {
 public:
  // Throws std::invalid_argument unless knots increase strictly, there is one coefficient
  // vector of size n per segment, and every number is finite.
  PiecewisePolynomial(std::shared_ptr<const LegendreBasis> basis, std::vector<double> knots,
                      std::vector<Eigen::VectorXd> coefficients);

  const LegendreBasis& basis() const { return *basis_; }
  const std::shared_ptr<const LegendreBasis>& shared_basis() const { return basis_; }
  int segment_count() const { return static_cast<int>(coefficients_.size()); }
  const std::vector<double>& knots() const { return knots_; }
  double start_time() const { return knots_.front(); }
  double end_time() const { return knots_.back(); }
  double duration(int segment) const { return knots_[segment + 1] - knots_[segment]; }
  const Eigen::VectorXd& coefficients(int segment) const { return coefficients_[segment]; }

  // The segment that evaluates time t (see the convention above).
  int segment_at(double time) const;
  // dᵈx/dtᵈ at time t, any d ≥ 0 (zero for d ≥ n).
  double evaluate(double time, int derivative = 0) const;
  // The same on a given segment at local time s ∈ [0, T] (used at knots from both sides).
  double evaluate_segment(int segment, double local_time, int derivative) const;

  // dᵈx/dtᵈ on one segment as a Legendre series in τ = 2 s / T − 1: Σ_q a_q L_q(τ), q < n.
  // Exact up to rounding (LegendreBasis::legendre_series, then d differentiations of the
  // series, each times 2/T), and evaluating it needs one Legendre recurrence for every
  // derivative at once.
  Eigen::VectorXd legendre_series(int segment, int derivative) const;
  // The series of every derivative d = 0..max_derivative, for the cost of one, into `out`:
  // series d at out + d·n (n = basis().coefficients()), so a caller chooses the storage (the
  // feasibility report keeps it on the stack, one segment at a time).
  void legendre_series_through(int segment, int max_derivative, double* out) const;

  // Power-basis coefficients of one segment in local time: x = Σ_j a_j (t − t_w)^j, j = 0..n−1.
  Eigen::VectorXd monomial_coefficients(int segment) const;
  // The inverse: Legendre coefficients (B) of the polynomial Σ a_j s^j on a segment of the
  // given duration. Throws std::invalid_argument if a has more than n entries.
  static Eigen::VectorXd from_monomial(const LegendreBasis& basis, double duration,
                                       const Eigen::VectorXd& monomial);

  // ∫_{t_0}^{t_m} (dᵏx/dtᵏ)² dt for k = the basis's minimised derivative: the diagonal
  // form Σ_w Σ_p c_p² T_w/(2p+1), exact.
  double cost() const;
  // ∫ (dᵈx/dtᵈ)² dt for any d, exact up to rounding: Gauss–Legendre quadrature with
  // n points integrates polynomials of degree 2n−1 exactly, and the integrand has degree
  // at most 2n−2.
  double integral_of_squared_derivative(int derivative) const;

 private:
  std::shared_ptr<const LegendreBasis> basis_;
  std::vector<double> knots_;
  std::vector<Eigen::VectorXd> coefficients_;
};

// Gauss–Legendre nodes and weights on [−1, 1] with `count` points (Newton on L_count).
void gauss_legendre(int count, std::vector<double>& nodes, std::vector<double>& weights);

}  // namespace snapplan::planner
