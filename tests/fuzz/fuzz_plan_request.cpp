// libFuzzer target: any bytes as the serialized payload of a PlanRequest (cdr_bytes.h), taken
// in as the server does (server/request_book.h: summarize, take_in — limits, reading,
// validation). Beyond not crashing or hanging: a job or a refusal with reasons, and a job's
// problem is carried by a request unchanged (round_trips.h). Seeds: fuzz_seeds.cpp.
#include "cdr_bytes.h"
#include "round_trips.h"
#include "snapplan/idl/messages.h"
#include "snapplan/server/request_book.h"

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace snapplan;
  idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
  if (!fuzz::decode(std::span(data, size), snapplan_msg_PlanRequest_desc, request.get())) return 0;
  const server::ServiceLimits limits;
  const server::RequestSummary summary = server::summarize(*request);
  server::Intake intake = server::take_in(*request, summary, server::Clock::now(), limits);
  fuzz::require(intake.job.has_value() != intake.refused.has_value(), "a job or a refusal");
  if (intake.refused) {
    fuzz::require(!intake.refused->message.empty(), "a refusal says why");
    fuzz::require_one_outcome(false, intake.refused->errors);
    return 0;
  }
  fuzz::require_request_round_trip(intake.job->problem);
  return 0;
}
