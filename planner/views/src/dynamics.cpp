#include "snapplan/planner/views/dynamics.h"

#include <memory>
#include <ostream>
#include <stdexcept>

namespace snapplan::planner {

PlanModels vehicle_models(const Plan& plan) {
  PlanModels out;
  for (size_t v = 0; v < plan.vehicles.size(); ++v) {
    const VehiclePlan& vehicle = plan.vehicles[v];
    const std::string path = "vehicles[" + std::to_string(v) + "]";
    try {
      out.models.push_back(vehicle_model(vehicle.model, vehicle.parameters));
    } catch (const std::invalid_argument& e) {
      out.errors.push_back({path + ".model", e.what()});
      continue;
    }
    for (auto& error : out.models.back().validate(path + ".parameters"))
      out.errors.push_back(std::move(error));
  }
  return out;
}

DynamicsSampler::DynamicsSampler(const VehiclePlan& vehicle, VehicleModel model)
    : vehicle_(&vehicle), map_(std::move(model)) {}

FlatState DynamicsSampler::at(double t) {
  const FlatState state = map_(flat_outputs(*vehicle_, t), previous_ ? &*previous_ : nullptr);
  previous_ = state;
  return state;
}

ExtraColumns dynamics_columns(const Plan& plan, const std::vector<VehicleModel>& models) {
  if (models.size() != plan.vehicles.size())
    throw std::invalid_argument("dynamics_columns: one model per vehicle");
  auto samplers = std::make_shared<std::vector<DynamicsSampler>>();
  for (size_t v = 0; v < models.size(); ++v) samplers->emplace_back(plan.vehicles[v], models[v]);
  return {",thrust,tilt,p,q,r,u2,u3,u4,rotor1_rpm,rotor2_rpm,rotor3_rpm,rotor4_rpm",
          [samplers](size_t vehicle, double t, std::ostream& out) {
            const FlatState state = (*samplers)[vehicle].at(t);
            out << ',' << state.thrust << ',' << state.tilt();
            for (int i = 0; i < 3; ++i) out << ',' << state.body_rate[i];
            for (int i = 0; i < 3; ++i) out << ',' << state.moments[i];
            for (int i = 0; i < 4; ++i) out << ',' << state.signed_rotor_speed(i);
          }};
}

}  // namespace snapplan::planner
