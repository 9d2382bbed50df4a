// libFuzzer target: any bytes as a problem file (planner/io/problem_file.h: reading and
// validation). Beyond not crashing or hanging: one outcome with reasons, and a problem read
// is carried by a DDS request unchanged (round_trips.h). Seeds: examples/ and tests/support/.
#include "round_trips.h"
#include "snapplan/planner/io/problem_file.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace snapplan;
  const planner::ProblemReadResult read =
      planner::read_problem_text(std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::require_one_outcome(read.problem.has_value(), read.errors);
  if (read.problem) fuzz::require_request_round_trip(*read.problem);
  return 0;
}
