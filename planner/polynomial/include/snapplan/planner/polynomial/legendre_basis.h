#pragma once
// The Legendre basis of one polynomial segment (thesis §7.2.2). This is the convention of
// the plan file (snapplan.plan/1); a third party can evaluate a plan with it alone.
//
// Segment [t₀, t₁], duration T = t₁ − t₀, local time s = t − t₀ ∈ [0, T], and
//     τ = 2 s / T − 1 ∈ [−1, 1].
// With n = n_p coefficients and k = k_r (the minimised derivative), one axis is
//
//     x(t) = Σ_{p=0}^{n−k−1} c_p P_p(s)  +  Σ_{j=0}^{k−1} c_{n−k+j} s^j            (B)
//
// where L_p is the Legendre polynomial of degree p on [−1, 1] (L_0 = 1, L_1 = τ,
// (p+1) L_{p+1} = (2p+1) τ L_p − p L_{p−1}; L_p(1) = 1) and P_p is the unique polynomial with
//
//     dᵏP_p/dsᵏ (s) = L_p(τ),     dⁱP_p/dsⁱ (0) = 0 for i = 0..k−1.
//
// In closed form P_p(s) = (T/2)ᵏ (Jᵏ L_p)(τ), where (J f)(τ) = ∫_{−1}^{τ} f, and
// J L_0 = L_0 + L_1, J L_p = (L_{p+1} − L_{p−1}) / (2p+1) for p ≥ 1.
//
// So the first n−k coefficients are the Legendre coefficients of the k-th derivative, and
// the last k are the Taylor coefficients at the segment start: c_{n−k+j} = x⁽ʲ⁾(t₀) / j!.
// Because the L_p are orthogonal, the cost of the segment is diagonal:
//
//     ∫_{t₀}^{t₁} (dᵏx/dtᵏ)² dt = Σ_{p=0}^{n−k−1} c_p² T / (2p+1).
//
// Units: t in seconds, x in metres (radians for yaw); coefficients in the units that make
// (B) hold. Numerically, every basis function is evaluated as a Legendre series by the
// three-term recurrence (stable on [−1, 1]), never through power-basis coefficients.
#include <Eigen/Dense>

#include <memory>
#include <vector>

namespace snapplan::planner {

class LegendreBasis {
 public:
  // Shared, immutable tables for (coefficients n, minimised derivative k); 1 ≤ k < n ≤ 32.
  // Throws std::invalid_argument otherwise.
  static std::shared_ptr<const LegendreBasis> get(int coefficients, int minimized_derivative);

  int coefficients() const { return coefficients_; }
  int minimized_derivative() const { return minimized_derivative_; }
  int legendre_count() const { return coefficients_ - minimized_derivative_; }

  // Writes dᵈ/dsᵈ of every basis function at local time s of a segment of duration T into
  // values (size n), in the order of (B). Any derivative ≥ 0; orders ≥ n give zeros.
  void evaluate(double local_time, double duration, int derivative, double* values) const;
  Eigen::RowVectorXd row(double local_time, double duration, int derivative) const;
  // The segment x(s) = Σ_i c_i (basis function i) of duration T as a Legendre series in τ,
  // written to series[0..n−1]: exact up to rounding, from the basis functions' own series
  // (the Legendre functions' (T/2)ᵏ Jᵏ L_p and the monomials' (T/2)ʲ (1 + τ)ʲ).
  void legendre_series(const double* coefficients, double duration, double* series) const;
  // The same at the segment start (s = 0) or end (s = T), from tables of the series at
  // τ = ∓1 (no recurrence): what the constraint rows of a problem need.
  void evaluate_at_boundary(bool at_end, double duration, int derivative, double* values) const;
  // ∂/∂T of evaluate_at_boundary: how a boundary value of each basis function moves with
  // the segment's duration (for the gradient of the optimal cost in segment times).
  void boundary_duration_derivative(bool at_end, double duration, int derivative, double* values) const;

  // e_i such that the d-th derivative of basis function i at a fixed τ is a constant times
  // T^{e_i − d}: k for the Legendre functions ((T/2)ᵏ Jᵏ L_p), j for the monomial sʲ.
  int duration_power(int i) const {
    return i < coefficients_ - minimized_derivative_ ? minimized_derivative_
                                                     : i - (coefficients_ - minimized_derivative_);
  }

  // The diagonal of the cost Hessian of one segment: ∫(dᵏx/dtᵏ)² = cᵀ diag(w) c, with
  // w_p = T/(2p+1) for the Legendre functions and 0 for the k monomials.
  Eigen::VectorXd cost_weights(double duration) const;

 private:
  LegendreBasis(int coefficients, int minimized_derivative);

  int coefficients_;
  int minimized_derivative_;
  // series_[p][d]: Legendre coefficients (in τ) of dᵈ/dτᵈ (Jᵏ L_p), d = 0..n−1.
  std::vector<std::vector<Eigen::VectorXd>> series_;
  // monomial_series_[j]: Legendre coefficients of (1 + τ)ʲ, j = 0..k−1.
  std::vector<Eigen::VectorXd> monomial_series_;
  // boundary_[side][d][p]: the series of series_[p][d] summed at τ = −1 (side 0), +1 (side 1).
  std::vector<std::vector<double>> boundary_[2];
};

// Legendre polynomials L_0..L_{count−1} at τ, by the three-term recurrence.
void legendre_values(double tau, int count, double* values);

// f ← df/dτ for a Legendre series f_0..f_{count−1}, in place (the last becomes 0), by the
// backward recurrence b_p = (2p+1)(a_{p+1} + b_{p+2}/(2p+5)) of L'_m = Σ_{p<m, m−p odd} (2p+1) L_p.
void differentiate_legendre_series(double* series, int count);

// x^e for an integer e (negative allowed), by repeated multiplication.
double integer_power(double x, int e);

}  // namespace snapplan::planner
