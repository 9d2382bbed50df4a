#pragma once
// snapplan::Client: plans through a snapplan-server over DDS (loopback-only unless
// CYCLONEDDS_URI is set).
//
// Server choice: the client follows ServerStatus and addresses each request to the least
// loaded live server (load, then queue length, then id), so that with several servers on a
// domain each request is solved by exactly one. A request is sent again with the same id
// every `resend` (servers answer a repeated id idempotently: a reply lost before discovery
// completed costs a retry, not a second solve); when the addressed server is no longer live
// (no ServerStatus for idl::kServerLiveness: it may have died), and not before
// `attempt_timeout`, the same request goes to the next live server and is cancelled at the
// one left, so that no request is solved twice.
//
// Partitions: the client's requests, cancels and replies travel in its own partition
// (idl::client_partition); under DDS Security (`security`) the permissions bind that
// partition, and so the client id, to the client's identity (docs/security.md).
//
// Threads: one thread per Client reads every reply and drives every call's resends and
// failovers; callbacks run on it (they may call cancel(), not plan()). plan() and
// plan_async() may be called from any number of threads.
#include "snapplan/idl/dds.h"
#include "snapplan/idl/reply_status.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace snapplan::client {

struct CallOptions {
  std::chrono::milliseconds timeout{30000};         // for the final reply, retries included
  std::chrono::milliseconds resend{1000};           // send the request again after this long
  std::chrono::milliseconds attempt_timeout{5000};  // at least this long at one server
  double deadline_s = 0.0;                          // for the server; 0: its default
  int priority = 0;
  std::string request_id = {};     // empty: a fresh one; a call's id again: a retry
  std::string server_id = {};      // empty: the least loaded live server
  bool stream = false;             // intermediate replies, one per better incumbent
  bool include_plan_file = false;  // the final reply carries the whole plan file
  bool skip_feasibility = false;   // no feasibility report: the fastest reply
  bool require_feasible = false;   // not flyable: status unflyable (PlanOptions::require_feasible)
  double fit_margin = 0.0;         // > 0: slowed to within this fraction of every limit
};

// One reply: intermediate (is_final false: a better incumbent of one vehicle's obstacle
// search) or final (exactly one per call; replied false when none came within the timeout).
struct CallResult {
  std::string request_id;
  bool is_final = true;
  bool replied = false;  // false: no final reply within the timeout (is_final is true)
  idl::ReplyStatus status = idl::ReplyStatus::kNotRun;  // a plan status, or overloaded, cancelled
  int incumbent = 0;              // intermediate: its number; final: how many came before it
  double bound = 0.0, gap = 0.0;  // the obstacle search's lower bound on the cost, and its gap
  std::string server_id;
  // The reply's trajectories, status, message and reasons (status timeout: vehicles empty when
  // the deadline passed before any plan).
  std::optional<planner::Plan> plan;
  std::string plan_file;  // with include_plan_file: the plan file `snapplan plan` writes
  std::string error;      // why there is no plan
};

using ReplyCallback = std::function<void(const CallResult&)>;

class Client {
 public:
  // Throws std::invalid_argument when `client_id` cannot name a client
  // (idl::client_id_problem), std::runtime_error when DDS refuses the participant or an
  // endpoint (with security: when the permissions do not allow this client id).
  Client(uint32_t domain, std::string client_id, const std::optional<idl::Security>& security = std::nullopt);
  ~Client();  // calls still open get a final result (replied false) first
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Waits for the final reply.
  CallResult plan(const planner::Problem& problem, const CallOptions& options = {});
  // Returns the request id at once; `on_reply` gets every intermediate reply (with
  // options.stream) and then exactly one final result. Replies from a server the call was
  // not sent to, and final replies whose plan does not answer the request
  // (idl::plan_answers), are ignored (docs/service.md). Throws std::invalid_argument when
  // options.request_id names a call still open on this client.
  std::string plan_async(const planner::Problem& problem, const CallOptions& options, ReplyCallback on_reply);
  // Asks the servers to cancel an open call (sent again every `resend` until its final
  // reply, which then has status 101 cancelled — or its plan, when it finished first).
  // False when no call of this client has that id open.
  bool cancel(const std::string& request_id);
  const std::string& id() const { return client_id_; }

 private:
  struct Call;
  void run();  // the client's thread
  // Resends, failover and the timeout of one call; true when it ended (`ended` is set).
  bool drive(Call& call, std::chrono::steady_clock::time_point now, CallResult& ended);
  // Whether the call has been at its server for attempt_timeout and the server is not live.
  bool silent(const Call& call, std::chrono::steady_clock::time_point now) const;
  // A CancelRequest for the call, to `server` ("" every server).
  void send_cancel(const Call& call, const std::string& server);
  std::string partition() const { return idl::client_partition(client_id_); }
  // The least loaded live server not in `tried`; "" if none.
  std::string choose_server(const std::vector<std::string>& tried) const;

  std::string client_id_;
  idl::Participant participant_;
  idl::ServiceTopics topics_;
  idl::Entity requests_, cancels_, replies_, statuses_, waitset_;
  std::string nonce_;  // in fresh request ids: a client id reused later (a restart) repeats no id

  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Call>> calls_;  // open calls by request id
  std::map<std::string, idl::ServerView> servers_;      // the client's thread only
  long next_request_ = 0;
  bool closing_ = false;
  std::thread thread_;
};

}  // namespace snapplan::client
