#include "snapplan/planner/formulation/nondimensional.h"

#include "snapplan/planner/polynomial/polynomial_scaling.h"

#include <algorithm>
#include <cmath>

namespace snapplan::planner {

AxisScaling axis_scaling(const std::vector<Keyframe>& keyframes, int axis, double time_unit) {
  AxisScaling scaling;
  for (const Keyframe& keyframe : keyframes)
    if (keyframe.fixed[axis][0]) {
      scaling.shift = *keyframe.fixed[axis][0];
      break;
    }
  // β₂ is the largest deviation with its sign, so that the largest nondimensional value is
  // +1: rest-to-rest moves in any direction then share one nondimensional problem, 0 → 1.
  double largest = 0.0;
  for (const Keyframe& keyframe : keyframes)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (const auto& value = keyframe.fixed[axis][order]) {
        const double deviation =
            (*value - (order == 0 ? scaling.shift : 0.0)) * integer_power(time_unit, order);
        if (std::abs(deviation) > std::abs(largest)) largest = deviation;
      }
  scaling.scale = largest != 0.0 ? largest : 1.0;
  return scaling;
}

NondimensionalFrame::NondimensionalFrame(const std::vector<Keyframe>& keyframes) {
  const int m = static_cast<int>(keyframes.size()) - 1;
  time_unit = 0.5 * (keyframes.back().time - keyframes.front().time) / m;
  for (int w = 0; w < m; ++w) durations.push_back((keyframes[w + 1].time - keyframes[w].time) / time_unit);
  for (int axis = 0; axis < kAxisCount; ++axis) axes[axis] = axis_scaling(keyframes, axis, time_unit);
}

std::vector<FixedValues> NondimensionalFrame::fixed_values(const std::vector<Keyframe>& keyframes,
                                                           int axis) const {
  std::vector<FixedValues> fixed(keyframes.size());
  for (size_t i = 0; i < keyframes.size(); ++i)
    for (int order = 0; order <= kMaxFixedOrder; ++order)
      if (const auto& v = keyframes[i].fixed[axis][order])
        fixed[i][order] =
            (*v - (order == 0 ? axes[axis].shift : 0.0)) * integer_power(time_unit, order) / axes[axis].scale;
  return fixed;
}

bool NondimensionalFrame::map_back(const LegendreBasis& basis,
                                   const Eigen::Ref<const Eigen::VectorXd>& solution, int axis,
                                   AxisCoefficients& coefficients) const {
  const int n = basis.coefficients();
  coefficients.clear();
  for (size_t w = 0; w < durations.size(); ++w) {
    coefficients.push_back(scaled_coefficients(basis, solution.segment(static_cast<Eigen::Index>(w) * n, n),
                                               time_unit, axes[axis].scale, axes[axis].shift));
    if (!coefficients.back().allFinite()) return false;
  }
  return true;
}

double NondimensionalFrame::cost_factor(int axis, int minimized_derivative) const {
  return axes[axis].scale * axes[axis].scale * integer_power(time_unit, 1 - 2 * minimized_derivative);
}

void NondimensionalFrame::share_position_scale() {
  double largest = 0.0;
  for (int axis = 0; axis < 3; ++axis) largest = std::max(largest, std::abs(axes[axis].scale));
  for (int axis = 0; axis < 3; ++axis) axes[axis].scale = std::copysign(largest, axes[axis].scale);
}

}  // namespace snapplan::planner
