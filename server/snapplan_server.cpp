// snapplan-server: the long-running DDS planning service (issue 7).
//
// Requests (snapplan_PlanRequest) are read, validated exactly as problem files are
// (idl/messages.h), queued by priority then deadline on a bounded queue, planned by a pool
// of workers (one KeyframePlanner each) and answered with exactly one final reply
// (snapplan_PlanReply, is_final) per request id:
//  * invalid requests get status invalid with every reason, and the server goes on;
//  * a full queue answers `overloaded` at once instead of growing;
//  * a repeated request id (same client) is answered from the stored final reply (the newest
//    --remember ones are kept), or, while it is queued or running, not at all (its one final
//    reply is coming);
//  * a request still queued when its deadline passes gets `timeout`; the obstacle search
//    gets the remaining time as its limit and replies `timeout` with its best plan (or, when
//    it found none by then, `timeout` with no vehicles);
//  * a CancelRequest, or SIGTERM/SIGINT, ends queued and running requests with `cancelled`
//    (a running obstacle search is interrupted between two nodes);
//  * with `stream`, every better incumbent of the obstacle search is sent at once as an
//    intermediate reply (is_final false, numbered), before the one final reply.
// ServerStatus is published every second and within 20 ms of a change of load
// (transient-local: late clients see it at once). With several servers on a domain, each
// serves the requests addressed to it (clients choose the least loaded live server) and
// unaddressed ones only while it is alone. One log line per request on stderr, written
// before its final reply. Options from flags and an optional --config file; DDS loopback-
// only unless CYCLONEDDS_URI (or --dds-config) is set (idl/dds.h). docs/service.md.
#include "snapplan/idl/dds.h"
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace snapplan;
using Clock = std::chrono::steady_clock;

std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }

struct Job {
  std::string key;  // client id + '\n' + request id
  std::string request_id, client_id;
  planner::Problem problem;
  std::string size;  // for the log
  int priority = 0;
  bool stream = false, include_plan_file = false, skip_feasibility = false;
  Clock::time_point received, deadline;
  long sequence = 0;
};

// Higher priority first, then the earlier deadline, then arrival order.
bool runs_before(const Job& a, const Job& b) {
  if (a.priority != b.priority) return a.priority > b.priority;
  if (a.deadline != b.deadline) return a.deadline < b.deadline;
  return a.sequence < b.sequence;
}

struct Options {
  uint32_t domain = 0;
  std::string server_id;
  int workers = 2;
  int queue = 64;
  double default_deadline_s = 10.0;
  double max_deadline_s = 60.0;
  int max_keyframes = 100000;  // over all vehicles
  int max_obstacles = 1000;
  // Final replies kept for repeated request ids: the newest this many (a client repeats an id
  // within its call's timeout; the bound keeps memory flat however long the server runs).
  int remember = 1000;
};

// What a final reply is made of (kept for repeated request ids).
struct Stored {
  std::string client_id, request_id, size;
  int status = 0;
  planner::Plan plan;
  double queue_time_s = 0.0;
  int incumbents = 0;  // intermediate replies sent before it
  bool include_plan_file = false;
  double run_time_s = 0.0;  // in a worker
};

class Server {
 public:
  explicit Server(Options options)
      : options_(std::move(options)),
        participant_(options_.domain),
        topics_(participant_),
        requests_(idl::create_reader(participant_, topics_.request.get())),
        cancels_(idl::create_reader(participant_, topics_.cancel.get())),
        replies_(idl::create_writer(participant_, topics_.reply.get(), 1024)),
        status_(idl::create_writer(participant_, topics_.status.get(), 1, true)),
        peers_(idl::create_reader(participant_, topics_.status.get(), 64, true)) {}

  int run() {
    for (int w = 0; w < options_.workers; ++w) workers_.emplace_back([this] { work(); });
    std::cerr << "snapplan-server " << options_.server_id << ": domain " << options_.domain << ", "
              << options_.workers << " workers, queue " << options_.queue << "\n";
    // Woken by data on the request or cancel reader (or every 20 ms, for the status and the
    // stop flag): no polling delay on a request. The status goes out every second, and
    // within 20 ms of a change of load or queue length (clients choose by it).
    const idl::Entity waitset(idl::check(dds_create_waitset(participant_.get()), "cannot create a waitset"));
    for (const idl::Entity* reader : {&requests_, &cancels_})
      idl::check(dds_waitset_attach(waitset.get(), dds_create_readcondition(reader->get(), DDS_ANY_STATE), 0),
                 "cannot attach a read condition");
    auto next_status = Clock::now();
    while (!stop_requested) {
      take_requests();
      take_cancels();
      if (Clock::now() >= next_status || load_changed()) {
        publish_status();
        next_status = Clock::now() + std::chrono::seconds(1);
      }
      dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(20));
    }
    shut_down();
    return 0;
  }

 private:
  // Requests addressed to this server; unaddressed ones only while no other server is live
  // (clients address the server they choose from ServerStatus, so that with several servers
  // on a domain each request is solved by exactly one).
  void take_requests() {
    idl::take_each<snapplan_msg_ServerStatus>(peers_.get(), [this](const snapplan_msg_ServerStatus& status) {
      if (status.server_id && options_.server_id != status.server_id)
        peers_seen_[status.server_id] = Clock::now();
    });
    bool alone = true;
    for (const auto& [id, seen] : peers_seen_) alone &= Clock::now() - seen > idl::kServerLiveness;
    idl::take_each<snapplan_msg_PlanRequest>(requests_.get(), [&](const snapplan_msg_PlanRequest& request) {
      const bool addressed = request.server_id && *request.server_id;
      if (!(addressed ? options_.server_id == request.server_id : alone)) return;
      try {
        accept(request);
      } catch (const std::exception& e) {  // a defect in intake: answer it, log it, serve the next request
        planner::Plan failed;
        failed.status = planner::PlanStatus::kSolverFailed;
        failed.message = std::string("internal error (please report): ") + e.what();
        const std::string client_id = request.client_id ? request.client_id : "";
        const std::string request_id = request.request_id ? request.request_id : "";
        finish(client_id + '\n' + request_id, {client_id, request_id, "intake failed",
                                               static_cast<int>(failed.status), failed, 0.0, 0, false});
      }
    });
  }

  void accept(const snapplan_msg_PlanRequest& request) {
    const auto received = Clock::now();
    const std::string request_id = request.request_id ? request.request_id : "";
    const std::string client_id = request.client_id ? request.client_id : "";
    const std::string key = client_id + '\n' + request_id;
    {
      std::lock_guard lock(mutex_);
      if (const auto done = finished_.find(key);
          done != finished_.end()) {  // idempotent: the same final reply
        send(done->second);
        return;
      }
      if (pending_.count(key)) return;  // queued or running: its final reply is coming
    }
    size_t keyframes = 0;
    for (uint32_t v = 0; v < request.vehicles._length; ++v)
      keyframes += request.vehicles._buffer[v].keyframes._length;
    const std::string size = std::to_string(request.vehicles._length) + " vehicle(s), " +
                             std::to_string(keyframes) + " keyframe(s), " +
                             std::to_string(request.obstacles._length) + " obstacle(s)";
    auto refuse = [&](const std::string& message, std::vector<planner::ValidationError> errors) {
      planner::Plan plan;
      plan.status = planner::PlanStatus::kInvalid;
      plan.message = message;
      plan.errors = std::move(errors);
      finish(key, {client_id, request_id, size, static_cast<int>(plan.status), plan, 0.0, 0,
                   request.include_plan_file});
    };
    if (request_id.empty())
      return refuse("a request needs a request_id", {{"request_id", "must not be empty"}});
    if (!(request.deadline_s >= 0.0) || request.deadline_s > options_.max_deadline_s)
      return refuse("bad deadline", {{"deadline_s", "must be from 0 (the server's default) to " +
                                                        std::to_string(options_.max_deadline_s) + " s, got " +
                                                        std::to_string(request.deadline_s)}});
    if (keyframes > static_cast<size_t>(options_.max_keyframes) ||
        request.obstacles._length > static_cast<uint32_t>(options_.max_obstacles))
      return refuse("request too large", {{"vehicles", std::to_string(keyframes) + " keyframes and " +
                                                           std::to_string(request.obstacles._length) +
                                                           " obstacles; this server takes at most " +
                                                           std::to_string(options_.max_keyframes) + " and " +
                                                           std::to_string(options_.max_obstacles)}});
    idl::RequestReadResult read = idl::read_request(request);
    if (!read.problem)
      return refuse(std::to_string(read.errors.size()) + " validation error(s)", std::move(read.errors));
    Job job{key,
            request_id,
            client_id,
            std::move(*read.problem),
            size,
            request.priority,
            request.stream,
            request.include_plan_file,
            request.skip_feasibility,
            received,
            received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                           request.deadline_s > 0 ? request.deadline_s : options_.default_deadline_s)),
            sequence_++};
    std::unique_lock lock(mutex_);
    if (static_cast<int>(queue_.size()) >= options_.queue) {
      planner::Plan plan;
      plan.message =
          "the server's queue is full (" + std::to_string(options_.queue) + "): try again or another server";
      const Stored refused{client_id, request_id, size, idl::kStatusOverloaded, plan, 0.0, 0, false};
      log(refused);
      lock.unlock();
      return send(refused);  // not stored: a repeat later may find room
    }
    pending_.insert(key);
    queue_.push_back(std::move(job));
    std::push_heap(queue_.begin(), queue_.end(),
                   [](const Job& a, const Job& b) { return runs_before(b, a); });
    ready_.notify_one();
  }

  // A running request is interrupted (its flag); a queued one is marked and answered when a
  // worker takes it. A cancel of a request not seen yet is marked too (it may be on its way).
  void take_cancels() {
    idl::take_each<snapplan_msg_CancelRequest>(
        cancels_.get(), [this](const snapplan_msg_CancelRequest& cancel) {
          const std::string key = std::string(cancel.client_id ? cancel.client_id : "") + '\n' +
                                  (cancel.request_id ? cancel.request_id : "");
          std::lock_guard lock(mutex_);
          if (finished_.count(key)) return;
          cancelled_.insert(key);
          if (const auto running = running_.find(key); running != running_.end()) *running->second = true;
        });
  }

  void work() {
    planner::KeyframePlanner planner;
    for (;;) {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [this] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;
      std::pop_heap(queue_.begin(), queue_.end(),
                    [](const Job& a, const Job& b) { return runs_before(b, a); });
      Job job = std::move(queue_.back());
      queue_.pop_back();
      ++busy_;
      const bool cancelled = cancelled_.count(job.key) > 0 || stopping_;
      const auto interrupt = std::make_shared<std::atomic<bool>>(false);
      running_[job.key] = interrupt;
      lock.unlock();
      const auto start = Clock::now();
      Stored reply{job.client_id,
                   job.request_id,
                   job.size,
                   0,
                   {},
                   std::chrono::duration<double>(start - job.received).count(),
                   0,
                   job.include_plan_file};
      if (cancelled) {
        reply.plan.message = "cancelled before it ran";
        reply.status = idl::kStatusCancelled;
      } else if (start >= job.deadline) {
        reply.plan.status = planner::PlanStatus::kTimeout;
        reply.plan.message = "the deadline passed while the request was queued";
        reply.status = static_cast<int>(reply.plan.status);
      } else {
        job.problem.collision.time_limit_s = std::min(
            job.problem.collision.time_limit_s, std::chrono::duration<double>(job.deadline - start).count());
        planner::PlanOptions options;
        options.feasibility = !job.skip_feasibility;
        options.interrupted = [&] { return interrupt->load() || stop_requested.load(); };
        if (job.stream)
          options.on_incumbent = [&](const planner::IncumbentPlan& incumbent) {
            send_incumbent(job, incumbent, ++reply.incumbents);
          };
        try {
          planner.set_options(std::move(options));
          reply.plan = planner.plan(job.problem);
          planner.set_options({});           // the callbacks refer to this request
        } catch (const std::exception& e) {  // a defect, never bad input (validated): answer it and serve on
          reply.plan = planner::Plan{};
          reply.plan.status = planner::PlanStatus::kSolverFailed;
          reply.plan.message = std::string("internal error (please report): ") + e.what();
          planner = planner::KeyframePlanner();  // its caches may be inconsistent now
        }
        reply.status = static_cast<int>(reply.plan.status);
        if (reply.plan.vehicles.empty() && reply.plan.status != planner::PlanStatus::kInvalid &&
            Clock::now() >= job.deadline) {
          // The search's time limit was the deadline: it ran out before any plan.
          reply.status = static_cast<int>(planner::PlanStatus::kTimeout);
          reply.plan.message = "the deadline passed before any plan was found: " + reply.plan.message;
        }
        if (*interrupt || stop_requested)
          reply.status = idl::kStatusCancelled, reply.plan.message = "cancelled while it ran";
      }
      reply.run_time_s = std::chrono::duration<double>(Clock::now() - start).count();
      finish(job.key, std::move(reply));
      std::lock_guard done(mutex_);
      running_.erase(job.key);
      --busy_;
    }
  }

  // An intermediate reply: the vehicle's better trajectory, status feasible, the search's
  // bound and gap at that moment.
  void send_incumbent(const Job& job, const planner::IncumbentPlan& incumbent, int number) {
    planner::Plan plan;
    plan.status = planner::PlanStatus::kFeasible;
    plan.basis = job.problem.basis;
    plan.cost = incumbent.plan.cost;
    plan.message = "incumbent " + std::to_string(number) + " of vehicle \"" + incumbent.plan.id + "\"";
    plan.vehicles.push_back(incumbent.plan);
    idl::Sample<snapplan_msg_PlanReply> sample(&snapplan_msg_PlanReply_desc);
    idl::fill_reply(plan, *sample);
    sample->bound = incumbent.bound;
    sample->gap = (incumbent.plan.cost - incumbent.bound) / std::max(std::abs(incumbent.plan.cost), 1e-10);
    address(*sample, job.client_id, job.request_id, static_cast<int>(plan.status), number, false);
    dds_write(replies_.get(), sample.get());
  }

  // Logs the request, sends its final reply and records it (for repeats). Logged first, so
  // that whoever has the reply finds the line.
  void finish(const std::string& key, Stored stored) {
    {
      std::lock_guard lock(mutex_);
      log(stored);
    }
    send(stored);
    std::lock_guard lock(mutex_);
    pending_.erase(key);
    cancelled_.erase(key);
    finished_.emplace(key, std::move(stored));
    finished_order_.push_back(key);
    while (finished_order_.size() > static_cast<size_t>(options_.remember)) {
      finished_.erase(finished_order_.front());
      finished_order_.pop_front();
    }
    if (cancelled_.size() > static_cast<size_t>(options_.remember))
      cancelled_.clear();  // cancels of requests never seen
  }

  // One line per request on stderr, written at once (workers log concurrently); the caller
  // holds mutex_.
  static void log(const Stored& s) {
    std::ostringstream line;
    line << "request " << s.request_id << " from " << s.client_id << ": " << s.size << ", status " << s.status
         << ", queued " << s.queue_time_s * 1e3 << " ms, ran " << s.run_time_s * 1e3 << " ms";
    if (s.incumbents > 0) line << ", " << s.incumbents << " incumbent(s) streamed";
    line << "\n";
    std::cerr << line.str() << std::flush;
  }

  void address(snapplan_msg_PlanReply& reply, const std::string& client_id, const std::string& request_id,
               int status, int incumbent, bool is_final) const {
    reply.request_id = dds_string_dup(request_id.c_str());
    reply.client_id = dds_string_dup(client_id.c_str());
    reply.server_id = dds_string_dup(options_.server_id.c_str());
    reply.status = status;
    reply.incumbent = incumbent;
    reply.is_final = is_final;
  }

  // A final reply (with the plan file when asked for).
  void send(const Stored& s) {
    idl::Sample<snapplan_msg_PlanReply> sample(&snapplan_msg_PlanReply_desc);
    idl::fill_reply(s.plan, *sample);
    address(*sample, s.client_id, s.request_id, s.status, s.incumbents, true);
    sample->queue_time_s = s.queue_time_s;
    if (s.include_plan_file && !s.plan.vehicles.empty()) {
      dds_string_free(sample->plan_file);
      sample->plan_file = dds_string_dup(planner::write_plan_text(s.plan).c_str());
    }
    dds_write(replies_.get(), sample.get());
  }

  bool load_changed() {
    std::lock_guard lock(mutex_);
    return published_ != std::pair(busy_, queue_.size());
  }

  void publish_status() {
    idl::Sample<snapplan_msg_ServerStatus> sample(&snapplan_msg_ServerStatus_desc);
    sample->server_id = dds_string_dup(options_.server_id.c_str());
    sample->version = dds_string_dup("0.1.0");
    std::lock_guard lock(mutex_);
    published_ = {busy_, queue_.size()};
    sample->load = static_cast<double>(busy_) / options_.workers;
    sample->queue_length = static_cast<int32_t>(queue_.size());
    sample->capacity = options_.queue;
    dds_write(status_.get(), sample.get());
  }

  void shut_down() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
      for (auto& [key, interrupt] : running_) *interrupt = true;
    }
    ready_.notify_all();  // workers drain the queue with `cancelled` replies, then stop
    for (std::thread& worker : workers_) worker.join();
    std::cerr << "snapplan-server " << options_.server_id << ": stopped\n";
  }

  Options options_;
  idl::Participant participant_;
  idl::ServiceTopics topics_;
  idl::Entity requests_, cancels_, replies_, status_, peers_;
  std::map<std::string, Clock::time_point> peers_seen_;  // other servers' last ServerStatus
  std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<Job> queue_;  // a heap on runs_before
  std::set<std::string> pending_, cancelled_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> running_;  // interrupt flags
  std::map<std::string, Stored> finished_;
  std::deque<std::string> finished_order_;
  long sequence_ = 0;
  int busy_ = 0;
  std::pair<int, size_t> published_{-1, 0};  // busy_ and queue length in the last ServerStatus
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "snapplan-server: the snapplan planning service on DDS (loopback-only unless CYCLONEDDS_URI is set)"};
  Options options;
  options.server_id = "server-" + std::to_string(getpid());
  app.add_option("-d,--domain", options.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--server-id", options.server_id, "this server's id (requests may address it)")
      ->capture_default_str();
  app.add_option("-w,--workers", options.workers, "planning threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("-q,--queue", options.queue, "queued requests before `overloaded`")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--default-deadline", options.default_deadline_s, "s, for requests without one")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-deadline", options.max_deadline_s, "s, the longest deadline accepted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-keyframes", options.max_keyframes, "keyframes per request, over all vehicles")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-obstacles", options.max_obstacles, "obstacles per request")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--remember", options.remember, "final replies kept for repeated request ids")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  std::string dds_config;
  app.add_option("--dds-config", dds_config,
                 "Cyclone DDS configuration (XML or file URI) instead of the built-in loopback-only one; as "
                 "CYCLONEDDS_URI, which it overrides");
  app.set_config("--config", "",
                 "a file with these options, `name = value` per line (TOML/INI); flags override it");
  CLI11_PARSE(app, argc, argv);
  if (!dds_config.empty()) setenv("CYCLONEDDS_URI", dds_config.c_str(), 1);  // the user's explicit choice
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  try {
    return Server(options).run();
  } catch (const std::exception& e) {
    std::cerr << "snapplan-server: " << e.what() << "\n";
    return 1;
  }
}
