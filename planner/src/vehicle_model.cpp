#include "snapplan/planner/vehicle_model.h"

#include <algorithm>
#include <array>

namespace snapplan::planner {

namespace {
constexpr std::array<std::string_view, 3> kModelNames = {"hummingbird", "kquad65", "kquad1000"};
}

std::span<const std::string_view> vehicle_model_names() { return kModelNames; }

bool is_known_vehicle_model(std::string_view name) {
  return std::find(kModelNames.begin(), kModelNames.end(), name) != kModelNames.end();
}

}  // namespace snapplan::planner
