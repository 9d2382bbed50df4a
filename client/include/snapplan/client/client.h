#pragma once
// snapplan::Client: plans through a snapplan-server over DDS (loopback-only unless
// CYCLONEDDS_URI is set). A request is sent again with the same id until its final reply
// arrives or the timeout passes (servers answer a repeated id idempotently), so a reply
// lost before discovery completed costs a retry, not the request.
#include "snapplan/idl/dds.h"
#include "snapplan/planner/plan.h"
#include "snapplan/planner/problem.h"

#include <chrono>
#include <optional>
#include <string>

namespace snapplan::client {

struct CallOptions {
  std::chrono::milliseconds timeout{30000};   // for the final reply, retries included
  std::chrono::milliseconds resend{1000};     // send the request again after this long
  double deadline_s = 0.0;                    // for the server; 0: its default
  int priority = 0;
  std::string request_id = {};                // empty: a fresh one
  std::string server_id = {};                 // empty: any server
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
  std::string client_id_;
  idl::Participant participant_;
  idl::Entity request_topic_, reply_topic_;
  idl::Entity requests_, replies_;
  long next_request_ = 0;
};

}  // namespace snapplan::client
