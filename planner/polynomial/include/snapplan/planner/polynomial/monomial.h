#pragma once
// Polynomials in the power basis of local time, p(s) = Σ_j a_j s^j (ascending), as other
// tools read them (the exports of planner/io/export_formats.h): evaluation, a shift of the
// origin, and the refit of a segment to a lower degree.
#include <Eigen/Dense>

namespace snapplan::planner {

// dᵈp/dsᵈ at s (Horner on the differentiated coefficients).
double evaluate_monomial(const Eigen::VectorXd& a, double s, int derivative = 0);

// The coefficients of q(u) = p(u + shift): exact up to rounding (Σ_{j≥k} a_j C(j,k) shift^{j−k}),
// so a segment split at s = shift keeps its polynomial.
Eigen::VectorXd shifted_monomial(const Eigen::VectorXd& a, double shift);

// The polynomial of `coefficients` entries (degree one less) closest to p on [0, duration]
// in L² that meets p's value and derivatives up to `matched_order` at both ends, so a chain
// of refitted segments keeps the continuity of the original up to that order. The L² error
// is minimised on s/duration ∈ [0, 1] with Gauss–Legendre quadrature exact for the degrees
// involved. Throws std::invalid_argument when 2 (matched_order + 1) > coefficients.
Eigen::VectorXd refit_monomial(const Eigen::VectorXd& a, double duration, int coefficients,
                               int matched_order);

}  // namespace snapplan::planner
