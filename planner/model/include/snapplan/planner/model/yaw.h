#pragma once
// Yaw as people write it (problem file `yaw_wrap`, docs/file-formats.md): headings that
// differ by whole turns are the same heading, so by default each given yaw is moved by a
// multiple of 2π to the nearest turn from the given yaw before it — yaw 3.0 then −3.0 turns
// by 0.28 rad, not by 6 — and the plan says which it moved. A yaw beyond a full turn reads
// like degrees and is warned about.
#include "snapplan/planner/model/problem.h"

#include <vector>

namespace snapplan::planner {

// A fixed yaw (order 0) to move: every vehicle's yaws after its first, in keyframe order, go
// by 2πn to within π of the one before them (after its own move). The note has the path
// ("vehicles[0].keyframes[2].yaw") and both values. Non-finite yaws are left to validation.
struct YawMove {
  size_t vehicle = 0, keyframe = 0;
  double yaw = 0.0;  // the moved value
  ValidationError note;
};
std::vector<YawMove> wrapped_yaws(const Problem& problem);
void apply(const std::vector<YawMove>& moves, Problem& problem);

// A note per given yaw with |ψ| > 2π: radians are expected (90 rad is 14 turns).
std::vector<ValidationError> yaw_warnings(const Problem& problem);

}  // namespace snapplan::planner
