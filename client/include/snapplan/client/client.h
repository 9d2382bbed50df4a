#pragma once
// snapplan::Client: plans through a snapplan-server over DDS (loopback-only unless
// CYCLONEDDS_URI is set).
//
// Server choice: the client follows ServerStatus and addresses each request to the least
// loaded live server (load, then queue length, then id), so that with several servers on a
// domain each request is solved by exactly one. A request is sent again with the same id
// every `resend` (servers answer a repeated id idempotently: a reply lost before discovery
// completed costs a retry, not a second solve); when a server gives no final reply within
// `attempt_timeout` (it may have died), the same request goes to the next live server.
#include "snapplan/idl/dds.h"
#include "snapplan/planner/plan.h"
#include "snapplan/planner/problem.h"

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace snapplan::client {

struct CallOptions {
  std::chrono::milliseconds timeout{30000};   // for the final reply, retries included
  std::chrono::milliseconds resend{1000};     // send the request again after this long
  std::chrono::milliseconds attempt_timeout{5000};  // then try another server
  double deadline_s = 0.0;                    // for the server; 0: its default
  int priority = 0;
  std::string request_id = {};                // empty: a fresh one
  std::string server_id = {};                 // empty: the least loaded live server
};

struct CallResult {
  bool replied = false;        // false: no final reply within the timeout
  int status = 0;              // the reply's status (planner::PlanStatus, or 100 overloaded, 101 cancelled)
  std::string server_id;
  std::optional<planner::Plan> plan;  // the reply's trajectories, status, message and reasons
  std::string error;           // why there is no plan
};

class Client {
 public:
  Client(uint32_t domain, std::string client_id);
  CallResult plan(const planner::Problem& problem, const CallOptions& options = {});
  const std::string& id() const { return client_id_; }

 private:
  // The least loaded live server not in `tried`, waiting up to `until` for one; "" if none.
  std::string choose_server(const std::vector<std::string>& tried, std::chrono::steady_clock::time_point until);

  std::string client_id_;
  idl::Participant participant_;
  idl::Entity request_topic_, reply_topic_, status_topic_;
  idl::Entity requests_, replies_, statuses_, waitset_;
  std::map<std::string, idl::ServerView> servers_;
  std::string nonce_;  // in fresh request ids: a client id reused later (a restart) repeats no id
  long next_request_ = 0;
};

}  // namespace snapplan::client
