// Sampling a plan (io/sampling.h): the CSV rows against direct evaluation, the sample times.
#include "snapplan/planner/io/sampling.h"
#include "test_problems.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace snapplan::planner {
namespace {

// Every CSV row equals direct evaluation (printed with 17 digits, so to rounding).
TEST(Sampling, CsvAgreesWithEvaluation) {
  const Plan plan = test_problems::two_vehicle_plan();
  std::ostringstream out;
  write_samples_csv(plan, 10.0, out);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "vehicle,t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,yaw,yaw_rate,yaw_acceleration");
  int rows = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string id, cell;
    std::getline(fields, id, ',');
    const VehiclePlan& vehicle = id == "quad" ? plan.vehicles[0] : plan.vehicles[1];
    std::vector<double> values;
    while (std::getline(fields, cell, ',')) values.push_back(std::stod(cell));
    ASSERT_EQ(values.size(), 19u);
    const double t = values[0];
    for (int order = 0; order <= 4; ++order)
      for (int axis = 0; axis < 3; ++axis)
        EXPECT_NEAR(values[1 + 3 * order + axis], vehicle.axes[axis].evaluate(t, order),
                    1e-15 * (1.0 + std::abs(values[1 + 3 * order + axis])));
    for (int order = 0; order <= 2; ++order)
      EXPECT_NEAR(values[16 + order], vehicle.axis(Axis::kYaw).evaluate(t, order),
                  1e-15 * (1.0 + std::abs(values[16 + order])));
    ++rows;
  }
  EXPECT_EQ(rows, 31 + 11);  // 0..3 s at 10 Hz, and 1..2 s
}

TEST(Sampling, TimesIncludeTheEnd) {
  const auto times = sample_times(0.0, 1.05, 10.0);
  ASSERT_EQ(times.size(), 12u);
  EXPECT_DOUBLE_EQ(times[10], 1.0);
  EXPECT_EQ(times.back(), 1.05);
  EXPECT_THROW(sample_times(0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_times(0.0, 1.0, INFINITY), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
