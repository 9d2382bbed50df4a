#include "snapplan/planner/model/yaw.h"

#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>

namespace snapplan::planner {

namespace {

constexpr int kYaw = static_cast<int>(Axis::kYaw);
constexpr double kTurn = 2.0 * std::numbers::pi;

std::string yaw_path(size_t vehicle, size_t keyframe) {
  return "vehicles[" + std::to_string(vehicle) + "].keyframes[" + std::to_string(keyframe) + "].yaw";
}

}  // namespace

std::vector<YawMove> planned_yaws(const Problem& problem) {
  std::vector<YawMove> moves;
  for (size_t v = 0; v < problem.vehicles.size(); ++v) {
    std::optional<double> previous;
    for (size_t k = 0; k < problem.vehicles[v].keyframes.size(); ++k) {
      const Keyframe& keyframe = problem.vehicles[v].keyframes[k];
      const std::optional<double>& given = keyframe.fixed[kYaw][0];
      if (keyframe.yaw_hold && previous) {
        moves.push_back({v, k, *previous, std::nullopt});
        continue;
      }
      if (!given || !std::isfinite(*given)) continue;
      double yaw = *given;
      if (previous && problem.yaw_wrap) {
        yaw = *given - kTurn * std::round((*given - *previous) / kTurn);
        if (yaw != *given) {
          std::ostringstream reason;
          reason << "planned as " << yaw << " rad, the heading of " << *given << " nearest to the yaw "
                 << *previous << " before it (a turn of " << yaw - *previous
                 << " rad); \"yaw_wrap\": false keeps yaws as given";
          moves.push_back({v, k, yaw, ValidationError{yaw_path(v, k), reason.str()}});
        }
      }
      previous = yaw;
    }
  }
  return moves;
}

void apply(const std::vector<YawMove>& moves, Problem& problem) {
  for (const YawMove& move : moves)
    problem.vehicles[move.vehicle].keyframes[move.keyframe].fixed[kYaw][0] = move.yaw;
}

std::vector<ValidationError> yaw_warnings(const Problem& problem) {
  std::vector<ValidationError> notes;
  for (size_t v = 0; v < problem.vehicles.size(); ++v) {
    std::optional<double> previous;  // the given yaw before, if any
    for (size_t k = 0; k < problem.vehicles[v].keyframes.size(); ++k) {
      const auto& yaw = problem.vehicles[v].keyframes[k].fixed[kYaw][0];
      if (!yaw) continue;
      const bool continues = previous && std::abs(*yaw - *previous) <= 0.5 * kTurn;  // a heading over turns
      previous = yaw;
      if (std::abs(*yaw) <= kTurn || continues) continue;
      std::ostringstream reason;
      reason << *yaw << " rad is " << std::abs(*yaw) / kTurn << " turns: yaw is in radians (" << *yaw
             << "° would be " << *yaw * std::numbers::pi / 180.0 << " rad)";
      notes.push_back({yaw_path(v, k), reason.str()});
    }
  }
  return notes;
}

}  // namespace snapplan::planner
