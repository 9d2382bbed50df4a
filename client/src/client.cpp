#include "snapplan/client/client.h"

#include "snapplan/idl/messages.h"

#include <algorithm>
#include <future>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace snapplan::client {

using Clock = std::chrono::steady_clock;

struct Client::Call {
  idl::Sample<snapplan_msg_PlanRequest> request{&snapplan_msg_PlanRequest_desc};
  CallOptions options;
  ReplyCallback on_reply;
  Clock::time_point end, addressed, next_send, next_cancel;
  std::string server;              // the server it is addressed to now (since `addressed`)
  std::vector<std::string> tried;  // servers it was addressed to (failover takes another)
  std::vector<std::string> left;   // servers it failed over from and cancelled at
  bool cancel = false;
  // Final replies not taken because their plan does not answer this request, and why the
  // last one did not (idl::plan_answers), for the timeout's message.
  int ignored = 0;
  std::string ignored_why;

  // Whether `server` is one this call was sent to: no other may answer it.
  bool sent_to(const std::string& server) const {
    return server == this->server || std::find(tried.begin(), tried.end(), server) != tried.end();
  }
  // A server's `cancelled` when this call failed over from it (the client's cancel, not the
  // user's): not the call's end, which the server it went to gives.
  bool left_with_cancel(const snapplan_msg_PlanReply& reply) const {
    return !cancel && reply.status == static_cast<int32_t>(idl::ReplyStatus::kCancelled) && reply.server_id &&
           std::find(left.begin(), left.end(), reply.server_id) != left.end();
  }
};

namespace {

CallResult result_of(const snapplan_msg_PlanReply& reply) {
  CallResult result;
  result.request_id = reply.request_id;
  result.is_final = reply.is_final;
  result.replied = true;
  result.status = static_cast<idl::ReplyStatus>(reply.status);
  result.incumbent = reply.incumbent;
  result.bound = reply.bound;
  result.gap = reply.gap;
  result.server_id = reply.server_id ? reply.server_id : "";
  if (idl::plan_status(result.status))
    result.plan = idl::read_reply(reply, result.error);
  else
    result.error = reply.message ? reply.message : "";
  if (reply.plan_file) result.plan_file = reply.plan_file;
  return result;
}

// The client id, or std::invalid_argument saying why it cannot be one.
std::string checked(std::string client_id) {
  if (const std::string problem = idl::client_id_problem(client_id); !problem.empty())
    throw std::invalid_argument("client id \"" + client_id.substr(0, 64) + "\" " + problem);
  return client_id;
}

}  // namespace

Client::Client(uint32_t domain, std::string client_id, const std::optional<idl::Security>& security)
    : client_id_(checked(std::move(client_id))),
      participant_(domain, security),
      topics_(participant_),
      requests_(idl::create_writer(participant_, topics_.request.get(), {.partition = partition()})),
      cancels_(idl::create_writer(participant_, topics_.cancel.get(), {.partition = partition()})),
      // Transient-local: a server's new reply writer may write before this reader matched it.
      replies_(idl::create_reader(participant_, topics_.reply.get(),
                                  {.depth = 1024, .durable = true, .partition = partition()})),
      statuses_(idl::create_reader(participant_, topics_.status.get(), {.depth = 64, .durable = true})),
      waitset_(idl::check(dds_create_waitset(participant_.get()), "cannot create a waitset")),
      nonce_(std::to_string(Clock::now().time_since_epoch().count())) {
  idl::check(dds_waitset_attach(waitset_.get(), dds_create_readcondition(replies_.get(), DDS_ANY_STATE), 0),
             "cannot attach a read condition");
  // Attached to itself, the waitset wakes on its own trigger (set by plan_async, cancel and
  // the destructor).
  idl::check(dds_waitset_attach(waitset_.get(), waitset_.get(), 0), "cannot attach the waitset to itself");
  thread_ = std::thread([this] { run(); });
}

Client::~Client() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  dds_waitset_set_trigger(waitset_.get(), true);
  thread_.join();
}

std::string Client::plan_async(const planner::Problem& problem, const CallOptions& options,
                               ReplyCallback on_reply) {
  auto call = std::make_unique<Call>();
  idl::fill_request(problem, *call->request);
  call->request->deadline_s = options.deadline_s;
  call->request->priority = options.priority;
  call->request->stream = options.stream;
  call->request->include_plan_file = options.include_plan_file;
  call->request->skip_feasibility = options.skip_feasibility;
  call->request->require_feasible = options.require_feasible;
  call->request->fit_margin = options.fit_margin;
  call->request->client_id = dds_string_dup(client_id_.c_str());
  call->request->server_id = dds_string_dup(options.server_id.c_str());
  call->options = options;
  call->on_reply = std::move(on_reply);
  call->server = options.server_id;
  const auto now = Clock::now();
  call->end = now + options.timeout;
  call->addressed = now;
  call->next_send = now;
  std::string request_id;
  {
    std::lock_guard lock(mutex_);
    request_id = options.request_id.empty()
                     ? client_id_ + "-" + nonce_ + "-" + std::to_string(next_request_++)
                     : options.request_id;
    if (calls_.count(request_id))
      throw std::invalid_argument("request id " + request_id + " is already open on this client");
    call->request->request_id = dds_string_dup(request_id.c_str());
    calls_.emplace(request_id, std::move(call));
  }
  dds_waitset_set_trigger(waitset_.get(), true);  // the client's thread sends it at once
  return request_id;
}

CallResult Client::plan(const planner::Problem& problem, const CallOptions& options) {
  std::promise<CallResult> final_result;
  std::future<CallResult> future = final_result.get_future();
  plan_async(problem, options, [&final_result](const CallResult& result) {
    if (result.is_final) final_result.set_value(result);
  });
  return future.get();
}

bool Client::cancel(const std::string& request_id) {
  {
    std::lock_guard lock(mutex_);
    const auto call = calls_.find(request_id);
    if (call == calls_.end()) return false;
    call->second->cancel = true;
    call->second->next_cancel = Clock::now();
  }
  dds_waitset_set_trigger(waitset_.get(), true);
  return true;
}

std::string Client::choose_server(const std::vector<std::string>& tried) const {
  const idl::ServerView* best = nullptr;
  for (const auto& [id, view] : servers_) {
    if (Clock::now() - view.seen > idl::kServerLiveness) continue;
    if (std::find(tried.begin(), tried.end(), id) != tried.end()) continue;
    if (!best ||
        std::tie(view.load, view.queue_length, view.id) < std::tie(best->load, best->queue_length, best->id))
      best = &view;
  }
  return best ? best->id : std::string();
}

bool Client::silent(const Call& call, Clock::time_point now) const {
  if (now - call.addressed < call.options.attempt_timeout) return false;
  const auto server = servers_.find(call.server);
  return server == servers_.end() || now - server->second.seen > idl::kServerLiveness;
}

void Client::send_cancel(const Call& call, const std::string& server) {
  idl::Sample<snapplan_msg_CancelRequest> cancel(&snapplan_msg_CancelRequest_desc);
  cancel->request_id = dds_string_dup(call.request->request_id);
  cancel->client_id = dds_string_dup(client_id_.c_str());
  cancel->server_id = dds_string_dup(server.c_str());
  idl::check(dds_write(cancels_.get(), cancel.get()), "cannot send the cancel request");
}

bool Client::drive(Call& call, Clock::time_point now, CallResult& ended) {
  if (now >= call.end) {
    ended.request_id = call.request->request_id;
    ended.error = call.tried.empty() && call.options.server_id.empty()
                      ? "no snapplan-server is live on this DDS domain (none published ServerStatus)"
                      : "no final reply to request " + ended.request_id + " within the timeout";
    if (call.ignored > 0)
      ended.error +=
          " (" + std::to_string(call.ignored) +
          " final reply(ies) whose plan does not answer the request were ignored: " + call.ignored_why + ")";
    return true;
  }
  if (call.options.server_id.empty() && (call.server.empty() || silent(call, now))) {
    std::string next = choose_server(call.tried);
    if (next.empty() && !call.tried.empty()) {  // every live server tried: start again
      call.tried.clear();
      next = choose_server(call.tried);
    }
    if (next.empty() && call.server.empty()) return false;  // none live yet: wait for one
    if (!next.empty() && next != call.server) {
      if (!call.server.empty()) {  // it may only be cut off: it must not solve the request too
        send_cancel(call, call.server);
        call.left.push_back(call.server);
      }
      call.server = next;
      dds_string_free(call.request->server_id);
      call.request->server_id = dds_string_dup(next.c_str());
      call.next_send = now;
    }
    if (!next.empty()) call.tried.push_back(next);
    call.addressed = now;
  }
  // Sent once a server's reader matched (docs/dependencies.md: an early sample is lost). The
  // server's reply writer for this client is made on its first request; transient-local,
  // it delivers what it wrote before this client's reader matched it.
  const bool matched = idl::wait_for_readers(requests_.get(), 1, std::chrono::milliseconds(0));
  if (matched && now >= call.next_send) {
    idl::check(dds_write(requests_.get(), call.request.get()), "cannot send the request");
    call.next_send = now + call.options.resend;
  }
  if (call.cancel && now >= call.next_cancel &&
      idl::wait_for_readers(cancels_.get(), 1, std::chrono::milliseconds(0))) {
    send_cancel(call, "");  // every server
    call.next_cancel = now + call.options.resend;
  }
  return false;
}

void Client::run() {
  for (bool done = false; !done;) {
    dds_waitset_set_trigger(waitset_.get(), false);
    idl::take_each<snapplan_msg_ServerStatus>(statuses_.get(), [this](const snapplan_msg_ServerStatus& s) {
      if (s.server_id)
        servers_[s.server_id] = {s.server_id, s.load, s.queue_length, s.capacity, Clock::now()};
    });
    std::vector<std::pair<ReplyCallback, CallResult>> deliveries;  // called with the lock released
    {
      std::lock_guard lock(mutex_);
      idl::take_each<snapplan_msg_PlanReply>(replies_.get(), [&](const snapplan_msg_PlanReply& reply) {
        if (!reply.client_id || client_id_ != reply.client_id || !reply.request_id) return;
        const auto call = calls_.find(reply.request_id);
        if (call == calls_.end()) return;  // ended already (a second server's final reply after a failover)
        Call& open = *call->second;
        // A reply from a server this call was not sent to is another peer's: not taken.
        if (!open.sent_to(reply.server_id ? reply.server_id : "") || open.left_with_cancel(reply)) return;
        if (!reply.is_final) {
          if (open.options.stream) deliveries.emplace_back(open.on_reply, result_of(reply));
          return;
        }
        CallResult result = result_of(reply);
        if (std::string why; result.plan && !idl::plan_answers(*open.request, *result.plan, why)) {
          ++open.ignored;
          open.ignored_why = std::move(why);
          return;  // the call waits on for a reply that answers it
        }
        deliveries.emplace_back(std::move(open.on_reply), std::move(result));
        calls_.erase(call);
      });
      const auto now = Clock::now();
      for (auto call = calls_.begin(); call != calls_.end();) {
        CallResult ended;
        if (closing_)
          ended.request_id = call->first, ended.error = "the client was destroyed before the final reply";
        if (closing_ || drive(*call->second, now, ended)) {
          deliveries.emplace_back(std::move(call->second->on_reply), std::move(ended));
          call = calls_.erase(call);
        } else {
          ++call;
        }
      }
      done = closing_;
    }
    for (auto& [on_reply, result] : deliveries) on_reply(result);
    if (!done) dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(5));
  }
}

}  // namespace snapplan::client
