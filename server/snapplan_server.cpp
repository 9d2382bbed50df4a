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
// Beside its own topics it offers the ROS 2 service snapplan_msgs/srv/PlanTrajectory on
// rmw_cyclonedds's topics (server/ros_service.h, docs/ros2.md), and it runs under DDS
// Security with --security (docs/security.md).
// The rules above are the RequestBook's (server/request_book.h); this file is the DDS side.
#include "snapplan/idl/dds.h"
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/server/request_book.h"
#include "snapplan/server/ros_service.h"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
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
using server::Clock;
using server::FinalReply;

std::atomic<bool> stop_requested{false};
extern "C" void on_signal(int) { stop_requested = true; }

struct Options {
  uint32_t domain = 0;
  std::string server_id;
  int workers = 2;
  server::ServiceLimits limits;
  std::optional<idl::Security> security;
  std::string ros_service = server::kDefaultRosService;  // "": no ROS 2 service
};

// The DDS side of the service: readers and writers, the intake loop, the workers and the
// status. Every decision about requests is the RequestBook's (server/request_book.h).
class Server {
 public:
  explicit Server(Options options)
      : options_(std::move(options)),
        book_(options_.limits),
        rate_(options_.limits.client_rate, options_.limits.client_burst),
        participant_(options_.domain, options_.security),
        topics_(participant_),
        requests_(idl::create_reader(participant_, topics_.request.get(),
                                     {.partition = idl::kEveryClientPartition})),
        cancels_(idl::create_reader(participant_, topics_.cancel.get(),
                                    {.partition = idl::kEveryClientPartition})),
        status_(idl::create_writer(participant_, topics_.status.get(), {.depth = 1, .durable = true})),
        peers_(idl::create_reader(participant_, topics_.status.get(), {.depth = 64, .durable = true})),
        replies_(participant_, topics_.reply.get()) {
    if (options_.ros_service.empty()) return;
    // ROS 2's service topics (server/ros_service.h): default partition, the service's QoS.
    ros_request_topic_ =
        idl::Entity(idl::create_topic(participant_, &snapplan_msgs_srv_dds__PlanTrajectory_Request__desc,
                                      server::ros_request_topic(options_.ros_service).c_str()));
    ros_reply_topic_ =
        idl::Entity(idl::create_topic(participant_, &snapplan_msgs_srv_dds__PlanTrajectory_Response__desc,
                                      server::ros_reply_topic(options_.ros_service).c_str()));
    ros_requests_ = idl::Entity(idl::create_reader(participant_, ros_request_topic_.get()));
    ros_replies_ = idl::Entity(idl::create_writer(participant_, ros_reply_topic_.get()));
  }

  int run() {
    for (int w = 0; w < options_.workers; ++w) workers_.emplace_back([this] { work(); });
    std::cerr << "snapplan-server " << options_.server_id << ": domain " << options_.domain << ", "
              << options_.workers << " workers, queue " << options_.limits.queue
              << (options_.ros_service.empty() ? "" : ", ROS 2 service /" + options_.ros_service) << "\n";
    // Woken by data on the request or cancel reader (or every 20 ms, for the status and the
    // stop flag): no polling delay on a request. The status goes out every second, and
    // within 20 ms of a change of load or queue length (clients choose by it).
    const idl::Entity waitset(idl::check(dds_create_waitset(participant_.get()), "cannot create a waitset"));
    for (const idl::Entity* reader : {&requests_, &cancels_, &ros_requests_})
      if (reader->get())
        idl::check(
            dds_waitset_attach(waitset.get(), dds_create_readcondition(reader->get(), DDS_ANY_STATE), 0),
            "cannot attach a read condition");
    auto next_status = Clock::now();
    while (!stop_requested) {
      take_requests();
      take_cancels();
      if (Clock::now() >= next_status || book_.load_changed()) {
        publish_status();
        next_status = Clock::now() + std::chrono::seconds(1);
      }
      dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(20));
    }
    book_.stop();  // workers drain the queue with `cancelled` replies, then stop
    for (std::thread& worker : workers_) worker.join();
    std::cerr << "snapplan-server " << options_.server_id << ": stopped\n";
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
    // Taken into samples of our own: the worker that takes a job reads it (Job::read).
    idl::take_owned<snapplan_msg_PlanRequest>(
        requests_.get(), snapplan_msg_PlanRequest_desc,
        [&](const std::shared_ptr<const snapplan_msg_PlanRequest>& request, const dds_sample_info_t& info) {
          const bool addressed = request->server_id && *request->server_id;
          if (!(addressed ? options_.server_id == request->server_id : alone)) return;
          if (!speaks_for(requests_.get(), info, request->client_id, "request", request->request_id)) return;
          const server::RequestSummary summary = server::summarize(*request);
          accept({text(request->client_id), summary.request_id, summary.size(), request->include_plan_file,
                  std::nullopt},
                 [&](Clock::time_point received) {
                   return server::defer_take_in(request, received, options_.limits);
                 });
        });
    if (!ros_requests_.get()) return;
    // ROS 2 clients address no server: of the live servers, the one with the least id takes
    // them (with several servers, still one solve per request).
    bool first = true;
    for (const auto& [id, seen] : peers_seen_)
      first &= Clock::now() - seen > idl::kServerLiveness || id > options_.server_id;
    using RosRequest = snapplan_msgs_srv_dds__PlanTrajectory_Request_;
    idl::take_owned<RosRequest>(
        ros_requests_.get(), snapplan_msgs_srv_dds__PlanTrajectory_Request__desc,
        [&](const std::shared_ptr<const RosRequest>& request, const dds_sample_info_t&) {
          if (!first) return;
          const size_t bytes = request->problem_json ? std::strlen(request->problem_json) : 0;
          accept({server::ros_client_id(request->client_guid), std::to_string(request->sequence_number),
                  std::to_string(bytes) + " bytes of problem text", true,
                  server::RosHeader{request->client_guid, request->sequence_number}},
                 [&](Clock::time_point received) {
                   return server::defer_take_in_ros(request, received, options_.limits);
                 });
        });
  }

  static std::string text(const char* value) { return value ? value : ""; }

  // Whether the writer of a sample `reader` took may speak for `client_id`: it wrote in
  // that client's partition and no other. Under DDS Security only the client's identity may
  // write there (the permissions document), so requests, repeats and cancels are bound to
  // it; without, this stops a peer's slip, not an attacker. Logged when not.
  bool speaks_for(dds_entity_t reader, const dds_sample_info_t& info, const char* client_id, const char* what,
                  const char* id) {
    auto known = writer_client_.find(info.publication_handle);
    if (known == writer_client_.end()) {
      std::string owner;  // "": not one client's partition
      const std::string prefix = idl::kClientPartitionPrefix;
      if (const auto partitions = idl::writer_partitions(reader, info.publication_handle);
          partitions && partitions->size() == 1 && partitions->front().rfind(prefix, 0) == 0)
        owner = partitions->front().substr(prefix.size());
      if (!idl::client_id_problem(owner).empty()) owner.clear();
      if (writer_client_.size() >= 4096) writer_client_.clear();
      known = writer_client_.emplace(info.publication_handle, owner).first;
    }
    if (!known->second.empty() && known->second == text(client_id)) return true;
    log(std::string(what) + " " + server::loggable(text(id)) + " from client " +
        server::loggable(text(client_id)) + ": ignored, it was written in " +
        (known->second.empty() ? std::string("no one client's partition")
                               : "client " + known->second + "'s partition"));
    return false;
  }

  // A new request as it arrived, from our topics or from ROS 2's.
  struct Arrival {
    std::string client_id, request_id, size;  // size: for the log, before the problem is read
    bool include_plan_file = false;
    std::optional<server::RosHeader> ros;
    FinalReply reply() const {
      FinalReply reply = server::reply_to(client_id, request_id, size);
      reply.include_plan_file = include_plan_file;
      reply.ros = ros;
      return reply;
    }
  };

  // Intake, whatever the wire: repeats, the client's rate, then `take(received)` (the
  // limits and deadline; reading and validation are the worker's, Job::read), then the
  // queue. A defect in intake is answered and logged, and the next request is served.
  template <class Take>
  void accept(const Arrival& arrival, Take take) {
    const auto received = Clock::now();
    const std::string key = arrival.client_id + '\n' + arrival.request_id;
    try {
      std::optional<FinalReply> stored;
      switch (book_.admit(key, &stored)) {
        case server::RequestBook::Admission::kRepeat:
          return send(*stored);
        case server::RequestBook::Admission::kInProgress:
          return;  // its final reply is coming
        case server::RequestBook::Admission::kNew:
          break;
      }
      // The rate before any work on it; not stored, so that a repeat may pass.
      if (!rate_.allow(arrival.client_id, received)) {
        FinalReply limited = arrival.reply();
        limited.status = idl::ReplyStatus::kOverloaded;
        limited.plan.message = "client " + arrival.client_id + " is over its rate limit (" +
                               std::to_string(options_.limits.client_rate) + " requests/s, " +
                               std::to_string(options_.limits.client_burst) + " at once): try again later";
        return book_.answer(limited, log, [this](const FinalReply& r) { send(r); });
      }
      server::Intake intake = take(received);
      if (intake.refused) return finish(key, server::refused(arrival.reply(), std::move(*intake.refused)));
      FinalReply overloaded = server::reply_to(*intake.job);
      if (book_.enqueue(std::move(*intake.job))) return;
      overloaded.status = idl::ReplyStatus::kOverloaded;  // not stored: a repeat later may find room
      overloaded.plan.message = "the server's queue is full (" + std::to_string(options_.limits.queue) +
                                "): try again or another server";
      book_.answer(overloaded, log, [this](const FinalReply& r) { send(r); });
    } catch (const std::exception& e) {
      FinalReply failed = arrival.reply();
      failed.size = "intake failed";
      failed.plan.status = planner::PlanStatus::kSolverFailed;
      failed.plan.message = std::string("internal error (please report): ") + e.what();
      failed.status = idl::reply_status(failed.plan.status);
      finish(key, std::move(failed));
    }
  }

  void take_cancels() {
    idl::take_each<snapplan_msg_CancelRequest>(
        cancels_.get(), [this](const snapplan_msg_CancelRequest& cancel, const dds_sample_info_t& info) {
          // Addressed to another server (a client that failed over cancels at the one it left).
          if (cancel.server_id && *cancel.server_id && options_.server_id != cancel.server_id) return;
          if (!speaks_for(cancels_.get(), info, cancel.client_id, "cancel of", cancel.request_id)) return;
          book_.cancel(text(cancel.client_id) + '\n' + text(cancel.request_id));
        });
  }

  void work() {
    planner::KeyframePlanner planner;
    while (std::optional<server::Work> work = book_.next()) {
      const auto start = Clock::now();
      std::optional<FinalReply> unplanned = server::answer_without_running(*work, start);
      if (!unplanned && work->job.read) unplanned = read(work->job, start);
      FinalReply reply = unplanned ? std::move(*unplanned) : run(planner, *work, start);
      reply.run_time_s = std::chrono::duration<double>(Clock::now() - start).count();
      finish(work->job.key, std::move(reply));
      book_.release(work->job.key);
    }
  }

  // Reads and validates a job taken unread (Job::read): nothing when it is to be planned (the
  // job is then the one read), else its `invalid` reply — or, for a defect in reading, its
  // internal error.
  static std::optional<FinalReply> read(server::Job& job, Clock::time_point start) {
    FinalReply reply = server::reply_to(job);
    reply.queue_time_s = std::chrono::duration<double>(start - job.received).count();
    try {
      server::Intake intake = job.read();
      if (!intake.job) return server::refused(std::move(reply), std::move(*intake.refused));
      job = std::move(*intake.job);
      return std::nullopt;
    } catch (const std::exception& e) {
      reply.plan.status = planner::PlanStatus::kSolverFailed;
      reply.plan.message = std::string("internal error (please report): ") + e.what();
      reply.status = idl::reply_status(reply.plan.status);
      return reply;
    }
  }

  // Plans one job with the time left as its search limit, streaming incumbents when asked.
  FinalReply run(planner::KeyframePlanner& planner, server::Work& work, Clock::time_point start) {
    server::Job& job = work.job;
    FinalReply reply = server::reply_to(job);
    reply.queue_time_s = std::chrono::duration<double>(start - job.received).count();
    job.problem.collision.time_limit_s = server::search_time_limit(job, start);
    planner::PlanOptions options;
    options.feasibility = !job.skip_feasibility;
    options.require_feasible = job.require_feasible;
    options.fit_limits = job.fit_margin > 0.0;
    options.limit_margin = options.fit_limits ? job.fit_margin : 1.0;
    const std::shared_ptr<std::atomic<bool>> interrupt = work.interrupt;
    // Past the deadline by kOverrun, planning is abandoned at its next check
    // (PlanOptions::interrupted): the search stops itself at the deadline with its best plan,
    // and the checks after it get this long to finish.
    const Clock::time_point abandon_at = job.deadline + server::kOverrun;
    options.interrupted = [interrupt, abandon_at] {
      return interrupt->load() || stop_requested.load() || Clock::now() >= abandon_at;
    };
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
    server::settle_status(reply, Clock::now() >= job.deadline, *interrupt || stop_requested);
    return reply;
  }

  // An intermediate reply: the better trajectories of a vehicle or of the whole team, status
  // feasible, the search's bound and gap at that moment (on Σ μ_q J_q).
  void send_incumbent(const server::Job& job, const planner::IncumbentPlan& incumbent, int number) {
    planner::Plan plan;
    plan.status = planner::PlanStatus::kFeasible;
    plan.basis = job.problem.basis;
    std::string ids;
    for (const planner::VehiclePlan& vehicle : incumbent.plans) {
      plan.cost += vehicle.cost;
      ids += (ids.empty() ? "\"" : ", \"") + vehicle.id + "\"";
    }
    plan.message = "incumbent " + std::to_string(number) +
                   (incumbent.plans.size() > 1 ? " of the team " : " of vehicle ") + ids;
    plan.vehicles = incumbent.plans;
    idl::Sample<snapplan_msg_PlanReply> sample(&snapplan_msg_PlanReply_desc);
    idl::fill_reply(plan, *sample);
    sample->bound = incumbent.bound;
    sample->gap = (incumbent.cost - incumbent.bound) / std::max(std::abs(incumbent.cost), 1e-10);
    address(*sample, job.client_id, job.request_id, idl::reply_status(plan.status), number, false);
    const std::shared_ptr<idl::Entity> writer = replies_.of(job.client_id);
    // A client's first request makes its reply writer, which its reader matches a moment
    // later; a late match gets only the last ReplyWriters::kHistory replies, and a fast search
    // streams more than that before it. So the first incumbent waits for the match (bounded:
    // a client that went away costs this once).
    if (number == 1) idl::wait_for_readers(writer->get(), 1, kStreamMatchWait);
    dds_write(writer->get(), sample.get());
  }
  static constexpr std::chrono::milliseconds kStreamMatchWait{2000};

  // One line per request on stderr, written at once (workers log concurrently).
  static void log(const std::string& line) { std::cerr << line + "\n" << std::flush; }

  void finish(const std::string& key, FinalReply reply) {
    book_.finish(key, std::move(reply), log, [this](const FinalReply& r) { send(r); });
  }

  void address(snapplan_msg_PlanReply& reply, const std::string& client_id, const std::string& request_id,
               idl::ReplyStatus status, int incumbent, bool is_final) const {
    reply.request_id = dds_string_dup(request_id.c_str());
    reply.client_id = dds_string_dup(client_id.c_str());
    reply.server_id = dds_string_dup(options_.server_id.c_str());
    reply.status = static_cast<int32_t>(status);
    reply.incumbent = incumbent;
    reply.is_final = is_final;
  }

  // A final reply (with the plan file when asked for); to a ROS 2 request, its response.
  void send(const FinalReply& reply) {
    if (reply.ros) {
      idl::Sample<snapplan_msgs_srv_dds__PlanTrajectory_Response_> response(
          &snapplan_msgs_srv_dds__PlanTrajectory_Response__desc);
      server::fill_ros_response(reply, *response);
      dds_write(ros_replies_.get(), response.get());
      return;
    }
    idl::Sample<snapplan_msg_PlanReply> sample(&snapplan_msg_PlanReply_desc);
    idl::fill_reply(reply.plan, *sample);
    address(*sample, reply.client_id, reply.request_id, reply.status, reply.incumbents, true);
    sample->queue_time_s = reply.queue_time_s;
    if (reply.include_plan_file && !reply.plan.vehicles.empty()) {
      dds_string_free(sample->plan_file);
      sample->plan_file = dds_string_dup(planner::write_plan_text(reply.plan).c_str());
    }
    dds_write(replies_.of(reply.client_id)->get(), sample.get());
  }

  void publish_status() {
    idl::Sample<snapplan_msg_ServerStatus> sample(&snapplan_msg_ServerStatus_desc);
    sample->server_id = dds_string_dup(options_.server_id.c_str());
    sample->version = dds_string_dup("0.1.0");
    const server::RequestBook::Load load = book_.published_load();
    sample->load = static_cast<double>(load.busy) / options_.workers;
    sample->queue_length = static_cast<int32_t>(load.queued);
    sample->capacity = options_.limits.queue;
    dds_write(status_.get(), sample.get());
  }

  Options options_;
  server::RequestBook book_;
  server::ClientRateLimit rate_;  // the intake thread's
  idl::Participant participant_;
  idl::ServiceTopics topics_;
  idl::Entity requests_, cancels_, status_, peers_;
  idl::Entity ros_request_topic_, ros_reply_topic_, ros_requests_, ros_replies_;  // unset: no ROS 2 service
  idl::ReplyWriters replies_;
  std::map<dds_instance_handle_t, std::string> writer_client_;  // whose partition a writer writes in
  std::map<std::string, Clock::time_point> peers_seen_;         // other servers' last ServerStatus
  std::vector<std::thread> workers_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "snapplan-server: the snapplan planning service on DDS (loopback-only unless CYCLONEDDS_URI is set)"};
  app.set_version_flag("--version", "snapplan-server " SNAPPLAN_VERSION);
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
  app.add_option("-q,--queue", options.limits.queue, "queued requests before `overloaded`")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--default-deadline", options.limits.default_deadline_s, "s, for requests without one")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-deadline", options.limits.max_deadline_s, "s, the longest deadline accepted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-keyframes", options.limits.max_keyframes, "keyframes per request, over all vehicles")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-obstacles", options.limits.max_obstacles, "obstacles per request")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--remember", options.limits.remember, "final replies kept for repeated request ids")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--remember-mib", options.limits.remember_mib,
                 "MiB of final replies kept for repeated request ids, at most (the oldest go first)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--client-rate", options.limits.client_rate,
                 "new requests per second a client may start on average (0: no limit); over it: overloaded")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--client-burst", options.limits.client_burst, "new requests a client may start at once")
      ->check(CLI::Range(1.0, 1e9))
      ->capture_default_str();
  std::string security_dir, identity = "server";
  app.add_option("--security", security_dir,
                 "DDS Security: a directory as scripts/make-security.sh makes (ca.pem, governance.p7s, "
                 "permissions.p7s, IDENTITY.pem, IDENTITY.key); docs/security.md")
      ->check(CLI::ExistingDirectory);
  app.add_option("--identity", identity, "with --security: the identity's name in that directory")
      ->capture_default_str();
  app.add_option(
         "--ros-service", options.ros_service,
         "the ROS 2 service (snapplan_msgs/srv/PlanTrajectory) offered beside the service's own topics, "
         "as rmw_cyclonedds names it; \"\" for none (docs/ros2.md)")
      ->check([](const std::string& name) { return name.empty() ? "" : server::ros_service_problem(name); })
      ->capture_default_str();
  std::string dds_config;
  app.add_option("--dds-config", dds_config,
                 "Cyclone DDS configuration (XML or file URI) instead of the built-in loopback-only one; as "
                 "CYCLONEDDS_URI, which it overrides");
  app.set_config("--config", "",
                 "a file with these options, `name = value` per line (TOML/INI); flags override it; an "
                 "unknown name is an error");
  app.allow_config_extras(CLI::config_extras_mode::error);  // `wrokers = 1` must not pass unseen
  CLI11_PARSE(app, argc, argv);
  if (!dds_config.empty()) setenv("CYCLONEDDS_URI", dds_config.c_str(), 1);  // the user's explicit choice
  if (!security_dir.empty()) options.security = idl::Security::in_directory(security_dir, identity);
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
