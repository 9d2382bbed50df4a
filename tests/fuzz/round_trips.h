#pragma once
// The invariants the fuzz targets check beyond "no crash, no hang": what the readers accept
// they also write, and what they write reads back to the same thing. A broken invariant
// aborts with a message, which libFuzzer reports as a crash and keeps as a reproducer.
#include "snapplan/planner/model/problem.h"

#include <string_view>
#include <vector>

namespace snapplan::fuzz {

[[noreturn]] void broken(std::string_view invariant);
inline void require(bool holds, std::string_view invariant) {
  if (!holds) broken(invariant);
}

// A reader's result: a value and no errors, or errors that each name a field's reason.
void require_one_outcome(bool has_value, const std::vector<planner::ValidationError>& errors);

// problem → request → problem is the identity (idl/messages.h): the request read back is
// accepted, and filling a request from it gives the same bytes.
void require_request_round_trip(const planner::Problem& problem);

}  // namespace snapplan::fuzz
