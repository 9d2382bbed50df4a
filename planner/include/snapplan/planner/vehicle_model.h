#pragma once
// Vehicle model presets by name (thesis §2.1, §7.4). The physical parameters arrive with
// the feasibility work; for keyframe planning only the name is checked and carried.
#include <span>
#include <string_view>

namespace snapplan::planner {

std::span<const std::string_view> vehicle_model_names();
bool is_known_vehicle_model(std::string_view name);

}  // namespace snapplan::planner
