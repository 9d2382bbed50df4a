#pragma once
// Polynomials in Bernstein form on u ∈ [0, 1], for certified extrema of polynomial
// quantities along a plan segment (speed², ‖r̈ + g z_W‖², one axis's derivative, …).
//
//   f(u) = Σ_{k=0}^{N} b_k C(N, k) uᵏ (1 − u)^{N−k}
//
// Why this form: f on [0, 1] lies in the convex hull of its coefficients, so max_k b_k
// bounds max f from above, b_0 = f(0) and b_N = f(1) are exact values, and de Casteljau
// subdivision at u = ½ gives the coefficients on each half (a convex combination, stable).
// Repeated subdivision makes the upper bound converge to the true maximum (quadratically
// near a smooth interior maximum), so the maximum is found with a certificate:
// the returned value is attained at the returned u, and no point of [0, 1] exceeds `bound`.
// A piece on which f is concave (all second differences of its coefficients negative) is not
// subdivided further: its maximum is at the root of f' (Newton's method), and concavity
// bounds f there by f(s) + |f'(s)| — four to five times fewer subdivisions on plan segments.
//
// Conversion from a plan segment never goes through power-basis coefficients (whose
// shifted-Legendre expansion cancels ~8 digits at degree 14): the segment's derivative is
// projected onto the Legendre polynomials by Gauss–Legendre quadrature (exact for its
// degree), and each shifted Legendre polynomial has the integer Bernstein coefficients
// L_p(2u − 1) = Σ_k (−1)^{p+k} C(p, k) B_k^p(u), raised to degree N by degree elevation.
#include "snapplan/planner/polynomial/piecewise_polynomial.h"

#include <Eigen/Dense>

#include <limits>
#include <vector>

namespace snapplan::planner {

class BernsteinPolynomial {
 public:
  BernsteinPolynomial() = default;
  explicit BernsteinPolynomial(Eigen::VectorXd coefficients);

  // dᵈx/dtᵈ of one segment as a function of u = (t − t_w)/T_w, degree n − 1.
  static BernsteinPolynomial from_segment(const PiecewisePolynomial& polynomial, int segment, int derivative);
  static BernsteinPolynomial constant(double value) {
    return BernsteinPolynomial(Eigen::VectorXd::Constant(1, value));
  }

  int degree() const { return static_cast<int>(coefficients_.size()) - 1; }
  const Eigen::VectorXd& coefficients() const { return coefficients_; }
  double operator()(double u) const;  // de Casteljau

  BernsteinPolynomial elevated(int degree) const;  // the same polynomial, higher degree
  // The same polynomial on [u0, u1] ⊂ [0, 1], reparametrised to [0, 1] (de Casteljau at u1,
  // then at u0/u1): the coefficients whose hull holds f on that sub-interval.
  BernsteinPolynomial restricted(double u0, double u1) const;
  BernsteinPolynomial operator+(const BernsteinPolynomial& other) const;
  BernsteinPolynomial operator*(const BernsteinPolynomial& other) const;
  BernsteinPolynomial operator*(double scale) const;

 private:
  Eigen::VectorXd coefficients_;
};

// The n Bernstein coefficients (degree n − 1 in u = (τ + 1)/2) of a Legendre series
// Σ_p a_p L_p(τ), p < n ≤ 32 (what from_segment converts; a caller with the series at hand,
// as PiecewisePolynomial::legendre_series_through gives it, skips the allocations).
void bernstein_from_legendre(const double* legendre, int n, double* out);

// Σ_a f_a² of three polynomials of one degree N, each given by its N + 1 coefficients, as
// the 2N + 1 coefficients of its Bernstein form: b_k = Σ_{i+j=k} C(N,i) C(N,j) Σ_a f_a,i f_a,j
// / C(2N,k). The squared norm of a plan's derivative without a temporary per product.
void sum_of_squares(const double* f0, const double* f1, const double* f2, int degree, double* out);

// Interpolation in Bernstein form, for constraint rows on sub-intervals (joint_position_qp.h):
// a polynomial of degree N is fixed by its values f_j at the N + 1 nodes s_j of
// interpolation_nodes(N) — Chebyshev–Lobatto points of [0, 1], ends included, so that
// b_0 = f(0) and b_N = f(1) — and its coefficients are b = values_to_bernstein(N) · f, the
// inverse of the Bernstein–Vandermonde matrix B_jk = C(N, k) s_jᵏ (1 − s_j)^{N−k}. At these
// nodes the map is well conditioned for the degrees a plan has (≈ 4e3 at N = 14; tested
// against the exact route of from_segment and restricted()). Built once per degree, N ≤ 31.
const std::vector<double>& interpolation_nodes(int degree);
const Eigen::MatrixXd& values_to_bernstein(int degree);

struct CertifiedExtremum {
  double value = 0.0;  // f(u), attained
  double u = 0.0;
  double bound = 0.0;  // max: f ≤ bound on [0, 1]; min: f ≥ bound
};

// The maximum (minimum) of f on [0, 1] to within `tolerance`: bound − value ≤ tolerance
// (unless max_nodes subdivisions run out first; the bound stays valid either way).
// `known`: a value attained elsewhere (another segment of the plan). The search stops once
// nothing left can beat it by more than `tolerance`, so bound ≤ max(value, known) + tolerance
// and the value may then be below `known`: a search over many segments refines only those
// that can hold the peak.
CertifiedExtremum certified_maximum(const BernsteinPolynomial& f, double tolerance,
                                    double known = -std::numeric_limits<double>::infinity(),
                                    int max_nodes = 20000);
CertifiedExtremum certified_minimum(const BernsteinPolynomial& f, double tolerance,
                                    double known = std::numeric_limits<double>::infinity(),
                                    int max_nodes = 20000);

}  // namespace snapplan::planner
