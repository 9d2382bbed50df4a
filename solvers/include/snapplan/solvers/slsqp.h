#pragma once
// NLopt's SLSQP (sequential least squares QP, Kraft 1988) on
//
//     min f(x)   s.t.   Σ_{i∈S_j} x_i = s_j  (j = 1..J),   lower ≤ x ≤ upper,
//
// with f smooth and its gradient exact. SLSQP starts from an identity Hessian: give it a
// problem scaled to order one. Sums over index ranges are the only equalities needed so far.
#include <functional>
#include <string>
#include <vector>

namespace snapplan::solvers {

struct SlsqpProblem {
  // f(x); fills `gradient` (same size as x) unless it is empty.
  std::function<double(const std::vector<double>& x, std::vector<double>& gradient)> objective;
  std::vector<double> lower, upper;  // ±infinity for none
  struct RangeSum {
    int begin, end;  // Σ x_i, i ∈ [begin, end)
    double value;
  };
  std::vector<RangeSum> sums;
};

struct SlsqpOptions {
  double relative_tolerance = 1e-10;  // on f between iterates
  int max_evaluations = 1000;
};

struct SlsqpResult {
  std::vector<double> x;
  double value = 0.0;
  bool converged = false;  // a tolerance was met or no progress is possible at machine precision
  std::string message;
};

// Throws std::invalid_argument on sizes that do not match.
SlsqpResult minimize_with_slsqp(const SlsqpProblem& problem, std::vector<double> start,
                                const SlsqpOptions& options = {});

}  // namespace snapplan::solvers
