#include "snapplan/server/request_book.h"

#include "snapplan/idl/messages.h"

#include <algorithm>
#include <sstream>

namespace snapplan::server {

std::string RequestSummary::size() const {
  return std::to_string(vehicles) + " vehicle(s), " + std::to_string(keyframes) + " keyframe(s), " +
         std::to_string(obstacles) + " obstacle(s)";
}

RequestSummary summarize(const snapplan_msg_PlanRequest& request) {
  RequestSummary summary{request.request_id ? request.request_id : "", request.deadline_s,
                         request.vehicles._length, 0, request.obstacles._length};
  for (uint32_t v = 0; v < request.vehicles._length; ++v)
    summary.keyframes += request.vehicles._buffer[v].keyframes._length;
  return summary;
}

std::optional<Refusal> refusal(const RequestSummary& request, const ServiceLimits& limits) {
  if (request.request_id.empty())
    return Refusal{"a request needs a request_id", {{"request_id", "must not be empty"}}};
  if (request.request_id.size() > kMaxRequestIdLength)
    return Refusal{
        "bad request id",
        {{"request_id", "is " + std::to_string(request.request_id.size()) + " characters long (at most " +
                            std::to_string(kMaxRequestIdLength) + ")"}}};
  if (!(request.deadline_s >= 0.0) || request.deadline_s > limits.max_deadline_s)
    return Refusal{
        "bad deadline",
        {{"deadline_s", "must be from 0 (the server's default) to " + std::to_string(limits.max_deadline_s) +
                            " s, got " + std::to_string(request.deadline_s)}}};
  if (request.keyframes > static_cast<size_t>(limits.max_keyframes) ||
      request.obstacles > static_cast<size_t>(limits.max_obstacles))
    return Refusal{
        "request too large",
        {{"vehicles", std::to_string(request.keyframes) + " keyframes and " +
                          std::to_string(request.obstacles) + " obstacles; this server takes at most " +
                          std::to_string(limits.max_keyframes) + " and " +
                          std::to_string(limits.max_obstacles)}}};
  return std::nullopt;
}

Clock::time_point deadline(Clock::time_point received, double deadline_s, const ServiceLimits& limits) {
  return received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                        deadline_s > 0 ? deadline_s : limits.default_deadline_s));
}

bool runs_before(const Job& a, const Job& b) {
  if (a.priority != b.priority) return a.priority > b.priority;
  if (a.deadline != b.deadline) return a.deadline < b.deadline;
  return a.sequence < b.sequence;
}

Intake take_in(const snapplan_msg_PlanRequest& request, const RequestSummary& summary,
               Clock::time_point received, const ServiceLimits& limits) {
  if (std::optional<Refusal> refused = refusal(summary, limits)) return {std::nullopt, std::move(refused)};
  idl::RequestReadResult read = idl::read_request(request);
  if (!(request.fit_margin == 0.0 || (request.fit_margin > 0.0 && request.fit_margin <= 1.0)))
    read.errors.push_back(
        {"fit_margin", "must be 0 (no fitting) or in (0, 1], got " + std::to_string(request.fit_margin)});
  if (!read.problem || !read.errors.empty())
    return {std::nullopt,
            Refusal{std::to_string(read.errors.size()) + " validation error(s)", std::move(read.errors)}};
  const std::string client_id = request.client_id ? request.client_id : "";
  Job job{client_id + '\n' + summary.request_id,
          summary.request_id,
          client_id,
          std::move(*read.problem),
          summary.size(),
          request.priority,
          request.stream,
          request.include_plan_file,
          request.skip_feasibility,
          received,
          deadline(received, request.deadline_s, limits)};
  job.require_feasible = request.require_feasible;
  job.fit_margin = request.fit_margin;
  return {std::move(job), std::nullopt};
}

Intake defer_take_in(std::shared_ptr<const snapplan_msg_PlanRequest> request, Clock::time_point received,
                     const ServiceLimits& limits) {
  const RequestSummary summary = summarize(*request);
  if (std::optional<Refusal> refused = refusal(summary, limits)) return {std::nullopt, std::move(refused)};
  const std::string client_id = request->client_id ? request->client_id : "";
  Job job{client_id + '\n' + summary.request_id,
          summary.request_id,
          client_id,
          planner::Problem{},
          summary.size(),
          request->priority,
          request->stream,
          request->include_plan_file,
          request->skip_feasibility,
          received,
          deadline(received, request->deadline_s, limits)};
  job.read = [request, summary, received, limits] { return take_in(*request, summary, received, limits); };
  return {std::move(job), std::nullopt};
}

FinalReply reply_to(std::string client_id, std::string request_id, std::string size) {
  FinalReply reply;
  reply.client_id = std::move(client_id);
  reply.request_id = std::move(request_id);
  reply.size = std::move(size);
  return reply;
}

FinalReply refused(FinalReply reply, Refusal refusal) {
  reply.plan.status = planner::PlanStatus::kInvalid;
  reply.plan.message = std::move(refusal.message);
  reply.plan.errors = std::move(refusal.errors);
  reply.status = idl::reply_status(reply.plan.status);
  return reply;
}

size_t stored_bytes(const FinalReply& reply) {
  size_t bytes = sizeof(FinalReply) + reply.client_id.size() + reply.request_id.size() + reply.size.size() +
                 reply.plan.message.size();
  for (const planner::ValidationError& error : reply.plan.errors)
    bytes += error.path.size() + error.reason.size();
  for (const planner::VehiclePlan& vehicle : reply.plan.vehicles) {
    bytes += sizeof(planner::VehiclePlan) + 1024;  // its reports, about
    for (const planner::PiecewisePolynomial& axis : vehicle.axes)
      for (int w = 0; w < axis.segment_count(); ++w)
        bytes += sizeof(double) * (axis.coefficients(w).size() + 1);
  }
  return bytes;
}

FinalReply reply_to(const Job& job) {
  FinalReply reply = reply_to(job.client_id, job.request_id, job.size);
  reply.include_plan_file = job.include_plan_file;
  reply.ros = job.ros;
  return reply;
}

std::string loggable(const std::string& id) {
  if (id.size() <= 64) return id;
  return id.substr(0, 64) + "...(" + std::to_string(id.size()) + " characters)";
}

std::string log_line(const FinalReply& reply) {
  std::ostringstream line;
  line << "request " << loggable(reply.request_id) << " from " << loggable(reply.client_id) << ": "
       << reply.size << ", status " << idl::to_string(reply.status) << ", queued " << reply.queue_time_s * 1e3
       << " ms, ran " << reply.run_time_s * 1e3 << " ms";
  if (reply.incumbents > 0) line << ", " << reply.incumbents << " incumbent(s) streamed";
  return line.str();
}

std::optional<FinalReply> answer_without_running(const Work& work, Clock::time_point now) {
  if (!work.cancelled && now < work.job.deadline) return std::nullopt;
  FinalReply reply = reply_to(work.job);
  reply.queue_time_s = std::chrono::duration<double>(now - work.job.received).count();
  if (work.cancelled) {
    reply.plan.message = "cancelled before it ran";
    reply.status = idl::ReplyStatus::kCancelled;
  } else {
    reply.plan.status = planner::PlanStatus::kTimeout;
    reply.plan.message = "the deadline passed while the request was queued";
    reply.status = idl::reply_status(reply.plan.status);
  }
  return reply;
}

double search_time_limit(const Job& job, Clock::time_point now) {
  return std::min(job.problem.collision.time_limit_s,
                  std::chrono::duration<double>(job.deadline - now).count());
}

void settle_status(FinalReply& reply, bool deadline_passed, bool interrupted) {
  reply.status = idl::reply_status(reply.plan.status);
  if (reply.plan.vehicles.empty() && reply.plan.status != planner::PlanStatus::kInvalid && deadline_passed) {
    // The search's time limit was the deadline: it ran out before any plan.
    reply.status = idl::ReplyStatus::kTimeout;
    reply.plan.message =
        reply.plan.message ==
                "interrupted"  // abandoned kOverrun past the deadline (PlanOptions::interrupted)
            ? "planning was abandoned " + std::to_string(kOverrun.count()) +
                  " s past the deadline, before a checked plan was ready"
            : "the deadline passed before any plan was found: " + reply.plan.message;
  }
  if (interrupted) {
    reply.status = idl::ReplyStatus::kCancelled;
    reply.plan.message = "cancelled while it ran";
  }
}

double ClientRateLimit::tokens_at(const Bucket& bucket, Clock::time_point now) const {
  return std::min(burst_, bucket.tokens + rate_ * std::chrono::duration<double>(now - bucket.at).count());
}

bool ClientRateLimit::allow(const std::string& client, Clock::time_point now) {
  if (rate_ <= 0.0) return true;
  if (buckets_.size() >= kMaxClients) {
    std::erase_if(buckets_, [&](const auto& entry) { return tokens_at(entry.second, now) >= burst_; });
    if (buckets_.size() >= kMaxClients) buckets_.clear();
  }
  Bucket& bucket = buckets_.try_emplace(client, Bucket{burst_, now}).first->second;
  bucket.tokens = tokens_at(bucket, now);
  bucket.at = now;
  if (bucket.tokens < 1.0) return false;
  bucket.tokens -= 1.0;
  return true;
}

RequestBook::Admission RequestBook::admit(const std::string& key, std::optional<FinalReply>* stored) {
  std::lock_guard lock(mutex_);
  if (const auto done = finished_.find(key); done != finished_.end()) {  // idempotent: the same final reply
    if (stored) *stored = done->second;
    return Admission::kRepeat;
  }
  return pending_.count(key) ? Admission::kInProgress : Admission::kNew;
}

bool RequestBook::enqueue(Job job) {
  std::lock_guard lock(mutex_);
  if (static_cast<int>(queue_.size()) >= limits_.queue) return false;
  job.sequence = sequence_++;
  pending_.insert(job.key);
  queue_.push_back(std::move(job));
  std::push_heap(queue_.begin(), queue_.end(), [](const Job& a, const Job& b) { return runs_before(b, a); });
  ready_.notify_one();
  return true;
}

std::optional<Work> RequestBook::next() {
  std::unique_lock lock(mutex_);
  ready_.wait(lock, [this] { return !queue_.empty() || stopping_; });
  if (queue_.empty()) return std::nullopt;
  std::pop_heap(queue_.begin(), queue_.end(), [](const Job& a, const Job& b) { return runs_before(b, a); });
  Work work{std::move(queue_.back()), false, std::make_shared<std::atomic<bool>>(false)};
  queue_.pop_back();
  ++busy_;
  work.cancelled = cancelled_.count(work.job.key) > 0 || stopping_;
  running_[work.job.key] = work.interrupt;
  return work;
}

void RequestBook::release(const std::string& key) {
  std::lock_guard lock(mutex_);
  running_.erase(key);
  --busy_;
}

void RequestBook::cancel(const std::string& key) {
  std::lock_guard lock(mutex_);
  if (finished_.count(key)) return;
  cancelled_.insert(key);
  if (const auto running = running_.find(key); running != running_.end()) *running->second = true;
}

void RequestBook::answer(const FinalReply& reply, const Log& log, const Send& send) {
  {
    std::lock_guard lock(mutex_);
    log(log_line(reply));
  }
  send(reply);
}

void RequestBook::finish(const std::string& key, FinalReply reply, const Log& log, const Send& send) {
  answer(reply, log, send);
  std::lock_guard lock(mutex_);
  pending_.erase(key);
  cancelled_.erase(key);
  const size_t bytes = stored_bytes(reply);
  if (finished_.emplace(key, std::move(reply)).second) {
    finished_order_.push_back(key);
    finished_bytes_ += bytes;
  }
  const size_t byte_limit = static_cast<size_t>(limits_.remember_mib) << 20;
  while (!finished_order_.empty() &&
         (finished_order_.size() > static_cast<size_t>(limits_.remember) || finished_bytes_ > byte_limit)) {
    const auto oldest = finished_.find(finished_order_.front());
    finished_bytes_ -= stored_bytes(oldest->second);
    finished_.erase(oldest);
    finished_order_.pop_front();
  }
  if (cancelled_.size() > static_cast<size_t>(limits_.remember))
    cancelled_.clear();  // cancels of requests never seen
}

void RequestBook::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto& [key, interrupt] : running_) *interrupt = true;
  }
  ready_.notify_all();
}

RequestBook::Load RequestBook::load() const {
  std::lock_guard lock(mutex_);
  return {busy_, queue_.size()};
}

bool RequestBook::load_changed() const {
  std::lock_guard lock(mutex_);
  return !(published_ == Load{busy_, queue_.size()});
}

RequestBook::Load RequestBook::published_load() {
  std::lock_guard lock(mutex_);
  published_ = {busy_, queue_.size()};
  return published_;
}

}  // namespace snapplan::server
