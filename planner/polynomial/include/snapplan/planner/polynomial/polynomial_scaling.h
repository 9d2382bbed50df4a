#pragma once
// Exact time and space scaling of Legendre-basis polynomials (thesis §6.2.1 temporal
// scaling, §6.2.2 spatial scaling, §7.2.5): an optimal plan maps to the optimal plan of the
// scaled problem without re-solving.
//
// For w(t) = β₁ + β₂ x(t₀ + (t − t₀')/α) — time stretched by α about the segment starts, space
// shifted by β₁ and scaled by β₂ — each segment's coefficients map as
//   c_p ← β₂ α⁻ᵏ c_p            (the n−k Legendre coefficients, since P_p scales as αᵏ)
//   c_{n−k+j} ← β₂ α⁻ʲ c_{n−k+j} (the Taylor coefficients), plus β₁ on j = 0,
// and the cost ∫(dᵏw/dtᵏ)² dt becomes β₂² α^{1−2k} times the original (α^−7 for snap).
#include "snapplan/planner/polynomial/piecewise_polynomial.h"

namespace snapplan::planner {

// One segment's coefficients under the map above (exact up to one rounding per entry).
Eigen::VectorXd scaled_coefficients(const LegendreBasis& basis, const Eigen::VectorXd& coefficients,
                                    double time_scale, double space_scale, double space_shift);

// t → origin + α (t − origin) for every knot; values unchanged at corresponding times.
// Throws std::invalid_argument unless α is positive and finite.
PiecewisePolynomial time_scaled(const PiecewisePolynomial& polynomial, double alpha, double origin);

// x → shift + scale · x (scale may be negative: a mirror). Throws unless both are finite.
PiecewisePolynomial space_mapped(const PiecewisePolynomial& polynomial, double scale, double shift);

}  // namespace snapplan::planner
