#pragma once
// Sampling a plan at a fixed rate, for flight stacks and plots.
//
// Times: t_0, t_0 + 1/rate, t_0 + 2/rate, … up to t_m, and t_m itself when the grid misses
// it by more than a nanosecond. Each time is computed as t_0 + i/rate (no accumulation).
#include "snapplan/planner/model/plan.h"

#include <ostream>
#include <vector>

namespace snapplan::planner {

// Throws std::invalid_argument unless rate is positive and finite and end ≥ start.
std::vector<double> sample_times(double start, double end, double rate_hz);

// One CSV row per vehicle and time, with the header
//   vehicle,t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,yaw,yaw_rate,yaw_acceleration
// in SI units (m, s, rad), 17 significant digits.
void write_samples_csv(const Plan& plan, double rate_hz, std::ostream& out);

}  // namespace snapplan::planner
