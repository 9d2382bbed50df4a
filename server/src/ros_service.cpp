#include "snapplan/server/ros_service.h"

#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"

#include <cctype>
#include <cstdio>
#include <string_view>

namespace snapplan::server {

std::string ros_request_topic(const std::string& service) { return "rq/" + service + "Request"; }
std::string ros_reply_topic(const std::string& service) { return "rr/" + service + "Reply"; }

std::string ros_service_problem(const std::string& service) {
  if (service.empty() || service.front() == '/' || service.back() == '/' ||
      service.find("//") != std::string::npos)
    return "must be tokens separated by single /, without a leading or trailing / (e.g. snapplan/plan)";
  for (size_t i = 0; i < service.size(); ++i) {
    const unsigned char c = service[i];
    if (!(std::isalnum(c) || c == '_' || c == '/')) return "may hold only letters, digits, _ and /";
    if (std::isdigit(c) && (i == 0 || service[i - 1] == '/')) return "has a token that starts with a digit";
  }
  return "";
}

std::string ros_client_id(uint64_t client_guid) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(client_guid));
  return std::string("ros/") + hex;
}

namespace {

std::optional<Refusal> text_refusal(std::string_view text) {
  if (text.size() <= kMaxRosProblemBytes) return std::nullopt;
  return Refusal{"request too large",
                 {{"problem_json", std::to_string(text.size()) + " bytes; this server takes at most " +
                                       std::to_string(kMaxRosProblemBytes)}}};
}

}  // namespace

Intake take_in_ros(const snapplan_msgs_srv_dds__PlanTrajectory_Request_& request, Clock::time_point received,
                   const ServiceLimits& limits) {
  const std::string_view text = request.problem_json ? request.problem_json : "";
  if (std::optional<Refusal> refused = text_refusal(text)) return {std::nullopt, std::move(refused)};
  planner::ProblemReadResult read = planner::read_problem_text(text);
  if (!read.problem)
    return {std::nullopt,
            Refusal{std::to_string(read.errors.size()) + " validation error(s)", std::move(read.errors)}};
  RequestSummary summary{std::to_string(request.sequence_number), request.deadline_s,
                         read.problem->vehicles.size(), 0, read.problem->obstacles.size()};
  for (const planner::Vehicle& vehicle : read.problem->vehicles)
    summary.keyframes += vehicle.keyframes.size();
  if (std::optional<Refusal> refused = refusal(summary, limits)) return {std::nullopt, std::move(refused)};
  const std::string client_id = ros_client_id(request.client_guid);
  Job job{client_id + '\n' + summary.request_id,
          summary.request_id,
          client_id,
          std::move(*read.problem),
          summary.size(),
          0,
          false,
          true,
          request.skip_feasibility,
          received,
          deadline(received, request.deadline_s, limits)};
  job.require_feasible = request.require_feasible;
  job.ros = RosHeader{request.client_guid, request.sequence_number};
  return {std::move(job), std::nullopt};
}

Intake defer_take_in_ros(std::shared_ptr<const snapplan_msgs_srv_dds__PlanTrajectory_Request_> request,
                         Clock::time_point received, const ServiceLimits& limits) {
  const std::string_view text = request->problem_json ? request->problem_json : "";
  if (std::optional<Refusal> refused = text_refusal(text)) return {std::nullopt, std::move(refused)};
  const std::string client_id = ros_client_id(request->client_guid);
  const std::string request_id = std::to_string(request->sequence_number);
  const bool in_range = request->deadline_s >= 0.0 && request->deadline_s <= limits.max_deadline_s;
  Job job{client_id + '\n' + request_id, request_id, client_id, planner::Problem{},
          std::to_string(text.size()) + " bytes of problem text", 0, false, true, request->skip_feasibility,
          received,
          // For the queue's order only: a deadline out of range is refused when read.
          deadline(received, in_range ? request->deadline_s : 0.0, limits)};
  job.ros = RosHeader{request->client_guid, request->sequence_number};
  job.read = [request, received, limits] { return take_in_ros(*request, received, limits); };
  return {std::move(job), std::nullopt};
}

void fill_ros_response(const FinalReply& reply, snapplan_msgs_srv_dds__PlanTrajectory_Response_& response) {
  response.client_guid = reply.ros ? reply.ros->client_guid : 0;
  response.sequence_number = reply.ros ? reply.ros->sequence_number : 0;
  response.status = static_cast<int32_t>(reply.status);
  response.status_name = dds_string_dup(idl::to_string(reply.status).c_str());
  response.message = dds_string_dup(reply.plan.message.c_str());
  const auto count = static_cast<uint32_t>(reply.plan.errors.size());
  response.errors._buffer = count ? dds_sequence_string_allocbuf(count) : nullptr;
  response.errors._length = response.errors._maximum = count;
  response.errors._release = true;
  for (uint32_t e = 0; e < count; ++e)
    response.errors._buffer[e] =
        dds_string_dup((reply.plan.errors[e].path + ": " + reply.plan.errors[e].reason).c_str());
  response.plan_json =
      dds_string_dup(reply.plan.vehicles.empty() ? "" : planner::write_plan_text(reply.plan).c_str());
  response.cost = reply.plan.cost;
}

}  // namespace snapplan::server
