#pragma once
// Nondimensionalisation (§6.2.1, (6.4)–(6.5)). Time: t = t₀ + α τ with α half the mean
// segment duration, so nondimensional segments last ~2, the length of the Legendre
// interval, and the basis factor (T/2)ᵏ is ~1 whatever the number of segments. (The thesis
// maps the whole problem to [0, 1]; with m segments of 1/m the KKT matrix would scale
// like m⁻ᵏ. Both maps are exact; ours keeps the matrix well conditioned: measured smallest
// singular value 2e-3 with segments of 2 against 3e-5 with segments of 1.) Space, per axis:
// w = β₁ + β₂ w̃ with β₁ the first fixed position and β₂ the largest nondimensional
// deviation of the fixed values, with its sign, so that |w̃⁽ʲ⁾| ≤ 1 at every fixed value and
// the largest is +1.
// The map back is exact (legendre_basis.h): for w(t) = β₁ + β₂ w̃((t − t₀)/α),
//   c_p = β₂ α⁻ᵏ c̃_p (Legendre part),  c_{n−k+j} = β₂ α⁻ʲ c̃_{n−k+j} (+ β₁ for j = 0),
// and the cost is β₂² α^{1−2k} times the nondimensional cost (α⁻⁷ for snap, (6.5)).
#include "snapplan/planner/model/problem.h"
#include "snapplan/planner/polynomial/legendre_basis.h"

#include <Eigen/Dense>

#include <array>
#include <vector>

namespace snapplan::planner {

struct AxisScaling {
  double shift = 0.0;  // β₁
  double scale = 1.0;  // β₂
};
// The spatial map of one axis of a vehicle (see above); time_unit is α.
AxisScaling axis_scaling(const std::vector<Keyframe>& keyframes, int axis, double time_unit);

using AxisCoefficients = std::vector<Eigen::VectorXd>;  // real units, per segment

// One vehicle in nondimensional time (§6.2.1): t = t₀ + α τ, and each axis's spatial map.
struct NondimensionalFrame {
  double time_unit = 1.0;         // α
  std::vector<double> durations;  // T̃_w
  std::array<AxisScaling, kAxisCount> axes;

  explicit NondimensionalFrame(const std::vector<Keyframe>& keyframes);
  // The fixed values of one axis in nondimensional units: w̃⁽ʲ⁾ = (w⁽ʲ⁾ − β₁[j = 0]) αʲ / β₂.
  std::vector<FixedValues> fixed_values(const std::vector<Keyframe>& keyframes, int axis) const;
  // The exact map back (6.5) of one axis's nondimensional solution (segment-major) to real
  // coefficients; false if they overflow.
  bool map_back(const LegendreBasis& basis, const Eigen::Ref<const Eigen::VectorXd>& solution, int axis,
                AxisCoefficients& coefficients) const;
  // β₂² α^{1−2k}: real cost of the axis = this × nondimensional cost.
  double cost_factor(int axis, int minimized_derivative) const;
  // Gives x, y and z one |β₂| (the largest; each keeps its sign). Needed wherever the axes
  // are solved together (corridors, polytopes): the nondimensional costs then add up to the
  // real one times a common factor, so the joint optimum is the real optimum. With one β₂
  // per axis the joint QP would weigh each axis by 1/β₂,a² and miss it.
  void share_position_scale();
};

}  // namespace snapplan::planner
