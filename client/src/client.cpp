#include "snapplan/client/client.h"

#include "snapplan/idl/messages.h"

#include <algorithm>
#include <thread>
#include <tuple>

namespace snapplan::client {

Client::Client(uint32_t domain, std::string client_id)
    : client_id_(std::move(client_id)),
      participant_(domain),
      request_topic_(idl::create_topic(participant_, &snapplan_msg_PlanRequest_desc, idl::kRequestTopic)),
      reply_topic_(idl::create_topic(participant_, &snapplan_msg_PlanReply_desc, idl::kReplyTopic)),
      status_topic_(idl::create_topic(participant_, &snapplan_msg_ServerStatus_desc, idl::kStatusTopic)),
      requests_(idl::create_writer(participant_, request_topic_.get())),
      replies_(idl::create_reader(participant_, reply_topic_.get(), 1024)),
      statuses_(idl::create_reader(participant_, status_topic_.get(), 64, true)),
      waitset_(idl::check(dds_create_waitset(participant_.get()), "cannot create a waitset")),
      nonce_(std::to_string(std::chrono::steady_clock::now().time_since_epoch().count())) {
  idl::check(dds_waitset_attach(waitset_.get(), dds_create_readcondition(replies_.get(), DDS_ANY_STATE), 0),
             "cannot attach a read condition");
}

std::string Client::choose_server(const std::vector<std::string>& tried, std::chrono::steady_clock::time_point until) {
  for (;;) {
    idl::take_each<snapplan_msg_ServerStatus>(statuses_.get(), [this](const snapplan_msg_ServerStatus& s) {
      if (!s.server_id) return;
      servers_[s.server_id] = {s.server_id, s.load, s.queue_length, s.capacity, std::chrono::steady_clock::now()};
    });
    const idl::ServerView* best = nullptr;
    for (const auto& [id, view] : servers_) {
      if (std::chrono::steady_clock::now() - view.seen > idl::kServerLiveness) continue;
      if (std::find(tried.begin(), tried.end(), id) != tried.end()) continue;
      if (!best || std::tie(view.load, view.queue_length, view.id) < std::tie(best->load, best->queue_length, best->id))
        best = &view;
    }
    if (best) return best->id;
    if (std::chrono::steady_clock::now() >= until) return {};
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

CallResult Client::plan(const planner::Problem& problem, const CallOptions& options) {
  CallResult result;
  const std::string request_id =
      options.request_id.empty() ? client_id_ + "-" + nonce_ + "-" + std::to_string(next_request_++) : options.request_id;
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
  std::vector<std::string> tried;
  while (std::chrono::steady_clock::now() < end) {
    std::string server = options.server_id;
    if (server.empty()) {
      server = choose_server(tried, end);
      if (server.empty() && !tried.empty()) tried.clear(), server = choose_server(tried, end);  // all tried: again
      if (server.empty()) {
        result.error = "no snapplan-server is live on this DDS domain (none published ServerStatus)";
        return result;
      }
    }
    tried.push_back(server);
    dds_string_free(request->server_id);
    request->server_id = dds_string_dup(server.c_str());
    // Both directions matched before the first send (DEPENDENCIES.md: an early reply is lost).
    if (!idl::wait_for_readers(requests_.get(), 1, remaining()) || !idl::wait_for_writers(replies_.get(), 1, remaining()))
      break;
    const auto attempt_end = std::min(end, std::chrono::steady_clock::now() + options.attempt_timeout);
    auto next_send = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < attempt_end) {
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
      dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(10));  // woken by a reply
    }
    if (!options.server_id.empty()) continue;  // an addressed server: keep trying it
  }
  result.error = "no final reply to request " + request_id + " within the timeout";
  return result;
}

}  // namespace snapplan::client
