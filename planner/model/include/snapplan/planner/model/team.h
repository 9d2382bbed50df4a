#pragma once
// The separation rule between two vehicles of a team (thesis §7.3.2, (7.8)) and its
// defaults. At a time t, with p = r_a(t) − r_b(t) (centres), the pair is separated when
//   |p_x| ≥ horizontal  or  |p_y| ≥ horizontal  or  p_z ≥ b_below_a  or  −p_z ≥ a_below_b.
//
// Defaults, from the vehicles' collision boxes (l_x, l_y, l_z), span s = max(l_x, l_y), and
// collision.margin m:
//   horizontal = (s_a + s_b)/2 + m: the world-aligned boxes cannot touch side by side;
//   a_below_b  = (l_z,a + l_z,b)/2 + m + downwash · s_b   if s_b ≥ 0.9 s_a (b of similar or
//                larger size: a must stay out of its downwash), else (l_z,a + l_z,b)/2 + m
//                (a larger vehicle may fly close beneath a smaller one);
//   b_below_a  likewise with a and b exchanged.
// The thesis gives the rule, not the numbers ("found experimentally"); one rotor span of
// the upper vehicle (team.downwash = 1) and "similar" meaning within 10 % are our choices.
// For two Hummingbirds (0.55 × 0.55 × 0.10 m, m = 0.05 m): 0.60 m side by side and 0.70 m
// one above the other; a kQuad1000 (0.67 m) may pass 0.16 m beneath a Hummingbird, while a
// Hummingbird keeps 0.83 m beneath a kQuad1000.
#include "snapplan/planner/model/problem.h"

#include <Eigen/Dense>

#include <cstddef>
#include <vector>

namespace snapplan::planner {

struct Separation {
  double horizontal = 0.0, a_below_b = 0.0, b_below_a = 0.0;  // m
};

// The collision time steps of a vehicle (§7.2.4): t_w + k/(n_k+1) T_w, k = 0..n_k, on every
// segment, and the last keyframe.
std::vector<double> collision_steps(const Vehicle& vehicle, int steps_per_segment);

// A time at which a pair's rule is enforced: a collision time step of either vehicle while
// both fly, or one of the `refine_points` equally spaced times between consecutive steps.
struct EnforcedTime {
  double time = 0.0;
  bool at_step = true;
};
std::vector<EnforcedTime> separation_times(const Vehicle& a, const Vehicle& b, int steps_per_segment,
                                           int refine_points);
// The steps of a pair from both vehicles' steps (increasing): those of either while both fly,
// once each; empty when their flights do not overlap.
std::vector<double> common_steps(const std::vector<double>& steps_a, const std::vector<double>& steps_b);
// Steps (increasing) with `refine_points` equally spaced times between consecutive ones.
std::vector<EnforcedTime> with_refinement(const std::vector<double>& steps, int refine_points);

// Whether the problem's team has pairs to separate: two or more vehicles and team.joint.
bool plans_as_team(const Problem& problem);
// The rule of vehicles a and b (indices): the problem's override for the pair, else the
// defaults above. The vehicles' models must be known (validated).
Separation separation(const Problem& problem, size_t a, size_t b);
// The largest of the six half-space slacks at p = r_a − r_b (distance beyond the one
// required, m): non-negative when the rule holds.
double separation_slack(const Separation& rule, const Eigen::Vector3d& p);

}  // namespace snapplan::planner
