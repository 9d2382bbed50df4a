#pragma once
// The scaling suites: random families of problems drawn from a seed, so that a user sees
// how each cost grows with size (docs/benchmarks.md). Each problem is built as a problem
// file's text and read by the file reader, so it gets the file's defaults and checks and can
// be written out to reproduce a case.
#include "snapplan/bench/suite.h"

#include <cstdint>
#include <string>
#include <vector>

namespace snapplan::bench {

// A random 3-D keyframe chain of `segments` one-second segments from rest to rest, steps of
// up to 1 m per axis: the unconstrained (equality-only) solve.
std::string keyframe_chain_text(int segments, uint64_t seed);
// The same chain with a 5 cm corridor on every segment (§6.2.1): the inequality QP.
std::string corridor_chain_text(int segments, uint64_t seed);
// A straight flight past `boxes` boxes, one per 1.5 m segment, each 0.4 m wide and shifted
// up to 0.3 m off the line at random (so most block it): the obstacle search (§7.2).
std::string box_field_text(int boxes, uint64_t seed);
// `vehicles` Hummingbirds swapping sides of a 2 m circle through its centre in 6 s around a
// pillar there, positions jittered by up to 0.15 m: the team search (§7.3), n_p = 9, n_k = 9.
std::string team_swap_text(int vehicles, uint64_t seed);

struct ScalingFamily {
  std::string name;       // "chain", "corridor", "boxes", "team"
  std::string size_unit;  // "segments", "boxes", "vehicles"
  std::vector<int> sizes;
};
// The families and their default sizes, in running order.
const std::vector<ScalingFamily>& scaling_families();

// The scaling suite: every family at every default size up to `max_size` (3 runs each, no
// feasibility report: the solve is what grows), one seed for all.
Suite scaling_suite(uint64_t seed, int max_size);

}  // namespace snapplan::bench
