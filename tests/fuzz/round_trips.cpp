#include "round_trips.h"

#include "cdr_bytes.h"
#include "snapplan/idl/messages.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace snapplan::fuzz {

void broken(std::string_view invariant) {
  std::fprintf(stderr, "snapplan fuzz: broken invariant: %.*s\n", static_cast<int>(invariant.size()),
               invariant.data());
  std::abort();
}

void require_one_outcome(bool has_value, const std::vector<planner::ValidationError>& errors) {
  require(has_value == errors.empty(), "a value exactly when there are no errors");
  for (const planner::ValidationError& error : errors)
    require(!error.reason.empty(), "every error gives its reason: " + error.path);
}

namespace {

std::vector<uint8_t> request_bytes(const planner::Problem& problem) {
  idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
  idl::fill_request(problem, *request);
  return encode(request.get(), snapplan_msg_PlanRequest_desc);
}

}  // namespace

void require_request_round_trip(const planner::Problem& problem) {
  const std::vector<uint8_t> bytes = request_bytes(problem);
  idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
  require(decode(bytes, snapplan_msg_PlanRequest_desc, request.get()), "an encoded request decodes");
  idl::RequestReadResult read = idl::read_request(*request);
  require_one_outcome(read.problem.has_value(), read.errors);
  require(read.problem.has_value(), "a valid problem's request is valid: " +
                                        (read.errors.empty() ? std::string() : to_string(read.errors[0])));
  require(request_bytes(*read.problem) == bytes, "problem -> request -> problem is the identity");
}

}  // namespace snapplan::fuzz
