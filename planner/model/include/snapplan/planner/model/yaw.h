#pragma once
// Yaw as people write it (problem file `yaw_wrap`, docs/file-formats.md): headings that
// differ by whole turns are the same heading, so by default each given yaw is moved by a
// multiple of 2π to the nearest turn from the given yaw before it — yaw 3.0 then −3.0 turns
// by 0.28 rad, not by 6 — and the plan says which it moved. A yaw beyond a full turn reads
// like degrees and is warned about.
#include "snapplan/planner/model/problem.h"

#include <vector>

namespace snapplan::planner {

// A yaw the planner plans other than the problem states it, in keyframe order per vehicle:
//  - "hold" (Keyframe::yaw_hold): the yaw of the nearest earlier keyframe that fixes one
//    (as planned), no note;
//  - with problem.yaw_wrap, every given yaw after the vehicle's first, moved by 2πn to within
//    π of the one before it (as planned); the note has the path
//    ("vehicles[0].keyframes[2].yaw") and both values.
// Non-finite yaws are left to validation.
struct YawMove {
  size_t vehicle = 0, keyframe = 0;
  double yaw = 0.0;  // the planned value
  std::optional<ValidationError> note;
};
std::vector<YawMove> planned_yaws(const Problem& problem);
void apply(const std::vector<YawMove>& moves, Problem& problem);

// A note per given yaw with |ψ| > 2π that does not continue the given yaw before it (within
// half a turn of it, as a heading turning over several turns does): radians are expected
// (90 rad is 14 turns). Headings that wind up over many turns are planned without a note.
std::vector<ValidationError> yaw_warnings(const Problem& problem);

}  // namespace snapplan::planner
