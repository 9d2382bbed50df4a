#include "snapplan/client/client.h"

#include "snapplan/idl/messages.h"

#include <thread>

namespace snapplan::client {

Client::Client(uint32_t domain, std::string client_id)
    : client_id_(std::move(client_id)),
      participant_(domain),
      request_topic_(idl::create_topic(participant_, &snapplan_msg_PlanRequest_desc, idl::kRequestTopic)),
      reply_topic_(idl::create_topic(participant_, &snapplan_msg_PlanReply_desc, idl::kReplyTopic)),
      requests_(idl::create_writer(participant_, request_topic_.get())),
      replies_(idl::create_reader(participant_, reply_topic_.get(), 1024)) {}

CallResult Client::plan(const planner::Problem& problem, const CallOptions& options) {
  CallResult result;
  const std::string request_id =
      options.request_id.empty() ? client_id_ + "-" + std::to_string(next_request_++) : options.request_id;
  idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
  idl::fill_request(problem, *request);
  request->request_id = dds_string_dup(request_id.c_str());
  request->client_id = dds_string_dup(client_id_.c_str());
  request->server_id = dds_string_dup(options.server_id.c_str());
  request->deadline_s = options.deadline_s;
  request->priority = options.priority;

  const auto end = std::chrono::steady_clock::now() + options.timeout;
  auto remaining = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
  };
  // Both directions matched before the first send (DEPENDENCIES.md: an early reply is lost).
  if (!idl::wait_for_readers(requests_.get(), 1, remaining()) || !idl::wait_for_writers(replies_.get(), 1, remaining())) {
    result.error = "no snapplan-server answered on this DDS domain within the timeout";
    return result;
  }
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    if (std::chrono::steady_clock::now() >= next_send) {
      idl::check(dds_write(requests_.get(), request.get()), "cannot send the request");
      next_send = std::chrono::steady_clock::now() + options.resend;
    }
    idl::take_each<snapplan_msg_PlanReply>(replies_.get(), [&](const snapplan_msg_PlanReply& reply) {
      if (result.replied || !reply.is_final || !reply.client_id || client_id_ != reply.client_id || !reply.request_id ||
          request_id != reply.request_id)
        return;
      result.replied = true;
      result.status = reply.status;
      result.server_id = reply.server_id ? reply.server_id : "";
      if (reply.status <= static_cast<int>(planner::PlanStatus::kCollision)) result.plan = idl::read_reply(reply, result.error);
      else result.error = reply.message ? reply.message : "";
    });
    if (result.replied) return result;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  result.error = "no final reply to request " + request_id + " within the timeout";
  return result;
}

}  // namespace snapplan::client
