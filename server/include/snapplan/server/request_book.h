#pragma once
// The planning service's policy, apart from its DDS plumbing (snapplan_server.cpp), so that
// it is tested without processes (tests/server/test_request_book.cpp):
//  * which requests are refused before they are queued, and why (limits, deadlines, ids);
//  * the queue: higher priority first, then the earlier deadline, then arrival; bounded;
//  * repeated request ids: the stored final reply (the newest `remember` ones), or nothing
//    while the request is queued or running (its one final reply is coming);
//  * cancels: a running request's interrupt flag is set, a queued one is answered
//    `cancelled` when a worker takes it, a cancel of a request not seen yet is kept;
//  * deadlines: a request still queued at its deadline is answered `timeout` unplanned;
//    a running one gets the time left as its search limit, and a search that ran out of it
//    before any plan is answered `timeout` (a plan with another status keeps it).
// docs/service.md says the same from a client's side.
#include "snapplan.h"  // generated: the DDS request type
#include "snapplan/idl/reply_status.h"
#include "snapplan/planner/model/plan.h"
#include "snapplan/planner/model/problem.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace snapplan::server {

using Clock = std::chrono::steady_clock;

struct ServiceLimits {
  int queue = 64;  // queued requests before `overloaded`
  double default_deadline_s = 10.0;
  double max_deadline_s = 60.0;
  // Keyframes over all vehicles: at 2·10⁴ a plan takes about 2.5 s and 140 MB, within the
  // default deadline (10⁵: 13 s and 0.7 GB, and one QP solve is not interrupted).
  int max_keyframes = 20000;
  int max_obstacles = 1000;
  // Final replies kept for repeated request ids: the newest this many (a client repeats an id
  // within its call's timeout; the bound keeps memory flat however long the server runs).
  int remember = 1000;
  int remember_mib = 256;  // and at most about this much memory (stored_bytes): the oldest go first
  // New requests a client may start per second on average (0: no limit), and at once.
  double client_rate = 0.0;
  double client_burst = 20.0;
};

// The longest request id taken (a client's own ids are under 160 characters): ids are kept
// for repeats and written in every log line.
inline constexpr size_t kMaxRequestIdLength = 256;
// An id as a log line shows it: whole up to 64 characters, else its start and its length.
std::string loggable(const std::string& id);

// What a request asks before its problem is read.
struct RequestSummary {
  std::string request_id;
  double deadline_s = 0.0;  // 0: the server's default
  size_t vehicles = 0, keyframes = 0, obstacles = 0;
  std::string size() const;  // "2 vehicle(s), 6 keyframe(s), 1 obstacle(s)", for the log
};

// What a request asks, read from its sample without reading its problem.
RequestSummary summarize(const snapplan_msg_PlanRequest& request);

// Why a request is refused as `invalid` before it is read further.
struct Refusal {
  std::string message;
  std::vector<planner::ValidationError> errors;
};
std::optional<Refusal> refusal(const RequestSummary& request, const ServiceLimits& limits);

// How long past its deadline a running request may go before it is abandoned at the
// planner's next check (PlanOptions::interrupted): the checks after a search that stopped
// at the deadline need a moment; a single QP solve is not interrupted.
inline constexpr std::chrono::seconds kOverrun{1};

// The moment a request received at `received` must be answered by.
Clock::time_point deadline(Clock::time_point received, double deadline_s, const ServiceLimits& limits);

// rmw_cyclonedds's request header of a ROS 2 request (ros_service.h), echoed in its response.
struct RosHeader {
  uint64_t client_guid = 0;
  int64_t sequence_number = 0;
};

struct Intake;

struct Job {
  std::string key;  // client id + '\n' + request id
  std::string request_id, client_id;
  planner::Problem problem;
  std::string size;  // for the log
  int priority = 0;
  bool stream = false, include_plan_file = false, skip_feasibility = false;
  Clock::time_point received, deadline;
  long sequence = 0;                            // set by RequestBook::enqueue
  bool require_feasible = false;                // PlanOptions::require_feasible
  double fit_margin = 0.0;                      // > 0: PlanOptions::fit_limits with this limit_margin
  std::optional<RosHeader> ros = std::nullopt;  // a ROS 2 request: answered on the ROS reply topic
  // Set while the request is not read yet: the intake thread only sized it (its limits and
  // deadline), and the worker that takes the job reads and validates it (this returns the
  // job to plan, or why it is refused), so that reading one request — a problem's geometry
  // costs up to about 0.1 s per obstacle — never holds up the intake of the others.
  std::function<Intake()> read = {};
};
// Higher priority first, then the earlier deadline, then arrival order.
bool runs_before(const Job& a, const Job& b);

// Intake of a new request received at `received`: the job to queue, or why it is refused
// (the limits, then the request read as a problem file is, then the options the file has
// not). The fuzz target tests/fuzz/fuzz_plan_request.cpp drives exactly this.
struct Intake {
  std::optional<Job> job;  // set when `refused` is not
  std::optional<Refusal> refused;
};
Intake take_in(const snapplan_msg_PlanRequest& request, const RequestSummary& summary,
               Clock::time_point received, const ServiceLimits& limits);
// What the intake thread does with a new request: its limits and deadline checked at once
// (refusal), its reading and validation (take_in) left to the worker that takes the job
// (Job::read, which keeps the sample alive).
Intake defer_take_in(std::shared_ptr<const snapplan_msg_PlanRequest> request, Clock::time_point received,
                     const ServiceLimits& limits);

// What a final reply is made of (kept for repeated request ids).
struct FinalReply {
  std::string client_id, request_id, size;
  idl::ReplyStatus status = idl::ReplyStatus::kNotRun;
  planner::Plan plan;
  double queue_time_s = 0.0;
  int incumbents = 0;  // intermediate replies sent before it
  bool include_plan_file = false;
  double run_time_s = 0.0;                      // in a worker
  std::optional<RosHeader> ros = std::nullopt;  // the job's: the reply goes out as a ROS 2 response
};
// The reply as `invalid` with the refusal's message and reasons.
FinalReply refused(FinalReply reply, Refusal refusal);
// About how much memory a stored final reply holds (its trajectories, messages, reasons).
size_t stored_bytes(const FinalReply& reply);
// An empty reply to one request (status not_run until set).
FinalReply reply_to(std::string client_id, std::string request_id, std::string size);
// An empty reply to a job: its ids, size, header and whether it wants the plan file.
FinalReply reply_to(const Job& job);
// The request's log line (one per request, without the newline).
std::string log_line(const FinalReply& reply);

// A queued job a worker took: answer it unplanned when `cancelled`; `interrupt` is set by a
// cancel or the shutdown while it runs.
struct Work {
  Job job;
  bool cancelled = false;
  std::shared_ptr<std::atomic<bool>> interrupt;
};

// The answer to a taken job that must not run (cancelled, or queued past its deadline).
std::optional<FinalReply> answer_without_running(const Work& work, Clock::time_point now);
// The search's time limit for a job starting at `now`: its own, or the time left.
double search_time_limit(const Job& job, Clock::time_point now);
// The final status of a planned job: `timeout` when the deadline passed before any plan was
// found (a plan keeps its own status, a collision included); `cancelled` when interrupted.
void settle_status(FinalReply& reply, bool deadline_passed, bool interrupted);

// Per-client token buckets (ServiceLimits::client_rate and client_burst): a client starts
// at most `burst` new requests at once and `rate` per second on average; repeats of a request
// id it sent before do not count. Memory is bounded: past kMaxClients buckets, the full ones
// (clients idle long enough to be like new) are dropped, and if none is full, all are.
class ClientRateLimit {
 public:
  static constexpr size_t kMaxClients = 4096;
  ClientRateLimit(double rate, double burst) : rate_(rate), burst_(burst) {}
  // Whether `client` may start a request at `now` (one token taken if so).
  bool allow(const std::string& client, Clock::time_point now);
  size_t clients() const { return buckets_.size(); }  // buckets kept

 private:
  struct Bucket {
    double tokens = 0.0;
    Clock::time_point at;
  };
  double tokens_at(const Bucket& bucket, Clock::time_point now) const;
  double rate_, burst_;
  std::map<std::string, Bucket> buckets_;
};

// The server's book of requests: queue, running, finished, cancels. Thread-safe: intake,
// cancels and workers call it concurrently.
class RequestBook {
 public:
  explicit RequestBook(ServiceLimits limits) : limits_(limits) {}

  enum class Admission { kNew, kRepeat, kInProgress };
  // Whether a request id was seen: kRepeat with its stored final reply.
  Admission admit(const std::string& key, std::optional<FinalReply>* stored);
  // Queues a job; false when the queue is full (nothing recorded: a repeat may find room).
  bool enqueue(Job job);
  // The next job by runs_before; blocks until there is one; nullopt once stopped and drained.
  std::optional<Work> next();
  // The worker let go of the job (after finish()).
  void release(const std::string& key);
  void cancel(const std::string& key);
  using Log = std::function<void(const std::string& line)>;
  using Send = std::function<void(const FinalReply& reply)>;
  // Logs the reply (`log`, under the book's lock so that lines never interleave) and sends it
  // (`send`, outside the lock): logged first, so that whoever has the reply finds the line.
  void answer(const FinalReply& reply, const Log& log, const Send& send);
  // answer(), then the reply is kept for repeats and the request is no longer pending.
  void finish(const std::string& key, FinalReply reply, const Log& log, const Send& send);
  // Interrupts every running job and makes next() drain the queue as cancelled.
  void stop();

  struct Load {
    int busy = 0;
    size_t queued = 0;
    bool operator==(const Load&) const = default;
  };
  Load load() const;
  // True when the load differs from the last one taken with published_load().
  bool load_changed() const;
  Load published_load();

 private:
  ServiceLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<Job> queue_;  // a heap on runs_before
  std::set<std::string> pending_, cancelled_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> running_;  // interrupt flags
  std::map<std::string, FinalReply> finished_;
  std::deque<std::string> finished_order_;
  size_t finished_bytes_ = 0;  // stored_bytes of finished_
  long sequence_ = 0;
  int busy_ = 0;
  Load published_{-1, 0};
  bool stopping_ = false;
};

}  // namespace snapplan::server
