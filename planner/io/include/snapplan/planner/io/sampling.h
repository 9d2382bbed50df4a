#pragma once
// Sampling a plan at a fixed rate, for flight stacks and plots.
//
// Times: t_0, t_0 + 1/rate, t_0 + 2/rate, … up to t_m, and t_m itself when the grid misses
// it by more than a nanosecond. Each time is computed as t_0 + i/rate (no accumulation).
#include "snapplan/planner/model/plan.h"

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace snapplan::planner {

// Throws std::invalid_argument unless rate is positive and finite and end ≥ start.
std::vector<double> sample_times(double start, double end, double rate_hz);

// Columns appended to every row (`snapplan sample --dynamics`: planner/views/dynamics.h).
// `row` is called for each vehicle's times in increasing order and writes ",v1,v2,…".
struct ExtraColumns {
  std::string header;  // ",name1,name2,…"
  std::function<void(size_t vehicle, double t, std::ostream& out)> row;
};

// One CSV row per vehicle and time, with the header
//   vehicle,t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,yaw,yaw_rate,yaw_acceleration
// (and `extra`'s) in SI units (m, s, rad), 17 significant digits.
void write_samples_csv(const Plan& plan, double rate_hz, std::ostream& out,
                       const ExtraColumns* extra = nullptr);

}  // namespace snapplan::planner
