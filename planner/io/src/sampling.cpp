#include "snapplan/planner/io/sampling.h"

#include <cmath>
#include <iomanip>
#include <stdexcept>

namespace snapplan::planner {

std::vector<double> sample_times(double start, double end, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("sample rate must be positive and finite");
  if (!(end >= start)) throw std::invalid_argument("sample_times: end before start");
  std::vector<double> times;
  const double count = std::floor((end - start) * rate_hz + 1e-9);
  if (count > 1e8) throw std::invalid_argument("sample_times: more than 1e8 samples requested");
  for (long i = 0; i <= static_cast<long>(count); ++i) times.push_back(std::min(end, start + i / rate_hz));
  if (end - times.back() > 1e-9) times.push_back(end);
  return times;
}

void write_samples_csv(const Plan& plan, double rate_hz, std::ostream& out, const ExtraColumns* extra) {
  out << "vehicle,t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,yaw,yaw_rate,yaw_acceleration"
      << (extra ? extra->header : "") << "\n";
  out << std::setprecision(17);
  for (size_t v = 0; v < plan.vehicles.size(); ++v) {
    const VehiclePlan& vehicle = plan.vehicles[v];
    for (double t : sample_times(vehicle.start_time(), vehicle.end_time(), rate_hz)) {
      out << vehicle.id << ',' << t;
      for (int order = 0; order <= 4; ++order)
        for (int axis = 0; axis < 3; ++axis) out << ',' << vehicle.axes[axis].evaluate(t, order);
      for (int order = 0; order <= 2; ++order) out << ',' << vehicle.axis(Axis::kYaw).evaluate(t, order);
      if (extra) extra->row(v, t, out);
      out << '\n';
    }
  }
}

}  // namespace snapplan::planner
