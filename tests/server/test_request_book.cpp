// The service's policy (server/request_book.h) without processes or DDS: refusals, queue
// order, a full queue, repeated ids, cancels of queued and running requests, deadlines, the
// bound on remembered replies, the shutdown drain, and the final status rules.
#include "snapplan/server/request_book.h"

#include "snapplan/planner/polynomial/legendre_basis.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace snapplan::server {
namespace {

Job job(const std::string& id, int priority, Clock::time_point deadline) {
  Job j;
  j.request_id = id;
  j.client_id = "c";
  j.key = "c\n" + id;
  j.priority = priority;
  j.received = Clock::now();
  j.deadline = deadline;
  return j;
}

const RequestBook::Log kNoLog = [](const std::string&) {};

TEST(RequestBook, RefusesMissingIdsBadDeadlinesAndOversizedRequests) {
  ServiceLimits limits;
  limits.max_keyframes = 10;
  limits.max_obstacles = 2;
  EXPECT_FALSE(refusal({"r", 0.0, 1, 10, 2}, limits));
  const auto no_id = refusal({"", 1.0, 1, 2, 0}, limits);
  ASSERT_TRUE(no_id);
  EXPECT_EQ(no_id->errors.at(0).path, "request_id");
  const auto late = refusal({"r", 61.0, 1, 2, 0}, limits);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->errors.at(0).path, "deadline_s");
  EXPECT_TRUE(refusal({"r", -1.0, 1, 2, 0}, limits));
  EXPECT_FALSE(refusal({std::string(kMaxRequestIdLength, 'r'), 1.0, 1, 2, 0}, limits));
  const auto long_id = refusal({std::string(10 << 20, 'r'), 1.0, 1, 2, 0}, limits);  // a 10 MB id
  ASSERT_TRUE(long_id);
  EXPECT_EQ(long_id->errors.at(0).path, "request_id");
  EXPECT_EQ(long_id->errors.at(0).reason, "is 10485760 characters long (at most 256)");
  FinalReply logged = reply_to("c", std::string(10 << 20, 'r'), "");
  EXPECT_LT(log_line(logged).size(), 300u);  // the log line shows its start and length
  EXPECT_NE(log_line(logged).find("...(10485760 characters)"), std::string::npos);
  const auto large = refusal({"r", 1.0, 1, 11, 0}, limits);
  ASSERT_TRUE(large);
  EXPECT_EQ(large->message, "request too large");
  EXPECT_EQ(large->errors.at(0).reason, "11 keyframes and 0 obstacles; this server takes at most 10 and 2");
  EXPECT_TRUE(refusal({"r", 1.0, 1, 3, 3}, limits));
  EXPECT_EQ((RequestSummary{"r", 0.0, 2, 6, 1}).size(), "2 vehicle(s), 6 keyframe(s), 1 obstacle(s)");
  const Clock::time_point t0{};
  EXPECT_EQ(deadline(t0, 0.0, limits) - t0, std::chrono::seconds(10));  // the server's default
  EXPECT_EQ(deadline(t0, 2.5, limits) - t0, std::chrono::milliseconds(2500));
}

// Priority first, then the earlier deadline, then arrival order.
TEST(RequestBook, QueueOrderIsPriorityThenDeadlineThenArrival) {
  RequestBook book(ServiceLimits{});
  const auto now = Clock::now();
  using std::chrono::seconds;
  ASSERT_TRUE(book.enqueue(job("late", 0, now + seconds(9))));
  ASSERT_TRUE(book.enqueue(job("early", 0, now + seconds(3))));
  ASSERT_TRUE(book.enqueue(job("urgent", 5, now + seconds(20))));
  ASSERT_TRUE(book.enqueue(job("early-too", 0, now + seconds(3))));
  std::vector<std::string> order;
  for (int i = 0; i < 4; ++i) order.push_back(book.next()->job.request_id);
  EXPECT_EQ(order, (std::vector<std::string>{"urgent", "early", "early-too", "late"}));
  EXPECT_EQ(book.load().busy, 4);
  EXPECT_EQ(book.load().queued, 0u);
}

TEST(RequestBook, FullQueueRefusesWithoutRecording) {
  ServiceLimits limits;
  limits.queue = 1;
  RequestBook book(limits);
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  EXPECT_TRUE(book.enqueue(job("a", 0, deadline)));
  EXPECT_FALSE(book.enqueue(job("b", 0, deadline)));
  EXPECT_EQ(book.admit("c\nb", nullptr), RequestBook::Admission::kNew);  // a repeat may find room
  EXPECT_EQ(book.admit("c\na", nullptr), RequestBook::Admission::kInProgress);
}

// A finished id is answered from the book; only the newest `remember` are kept.
TEST(RequestBook, RepeatsGetTheStoredReplyWithinTheRememberBound) {
  ServiceLimits limits;
  limits.remember = 2;
  RequestBook book(limits);
  std::vector<std::string> logged, sent;
  for (const char* id : {"a", "b", "c"}) {
    FinalReply reply = reply_to("c", id, "1 vehicle(s), 2 keyframe(s), 0 obstacle(s)");
    reply.status = idl::ReplyStatus::kOptimal;
    book.finish(
        std::string("c\n") + id, reply, [&](const std::string& line) { logged.push_back(line); },
        [&](const FinalReply& r) { sent.push_back(r.request_id); });
  }
  EXPECT_EQ(sent, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(
      logged.at(0),
      "request a from c: 1 vehicle(s), 2 keyframe(s), 0 obstacle(s), status optimal, queued 0 ms, ran 0 ms");
  std::optional<FinalReply> stored;
  EXPECT_EQ(book.admit("c\nc", &stored), RequestBook::Admission::kRepeat);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->request_id, "c");
  EXPECT_EQ(book.admit("c\na", &stored), RequestBook::Admission::kNew);  // forgotten: the oldest
}

// Stored replies are bounded by memory too, not only by count: replies of about 0.34 MiB each
// (a 1000-segment trajectory on four axes) with remember_mib = 1 keep the newest two; the
// count bound alone would keep all five.
TEST(RequestBook, StoredRepliesAreBoundedInMemory) {
  ServiceLimits limits;
  limits.remember_mib = 1;
  RequestBook book(limits);
  planner::VehiclePlan vehicle;
  std::vector<double> knots(1001);
  for (size_t k = 0; k < knots.size(); ++k) knots[k] = static_cast<double>(k);
  vehicle.axes.assign(
      4, planner::PiecewisePolynomial(planner::LegendreBasis::get(10, 4), knots,
                                      std::vector<Eigen::VectorXd>(1000, Eigen::VectorXd::Zero(10))));
  FinalReply reply = reply_to("c", "", "");
  reply.plan.vehicles = {vehicle};
  const size_t bytes = stored_bytes(reply);
  ASSERT_GT(bytes, size_t{4 * 1000 * 11 * 8});  // the coefficients and durations at least
  ASSERT_LT(bytes, size_t{1} << 19);            // two fit in 1 MiB,
  ASSERT_GT(3 * bytes, size_t{1} << 20);        // three do not
  for (const char* id : {"a", "b", "c", "d", "e"}) {
    reply.request_id = id;
    book.finish(
        std::string("c\n") + id, reply, [](const std::string&) {}, [](const FinalReply&) {});
  }
  for (const char* id : {"a", "b", "c"})
    EXPECT_EQ(book.admit(std::string("c\n") + id, nullptr), RequestBook::Admission::kNew) << id;
  for (const char* id : {"d", "e"})
    EXPECT_EQ(book.admit(std::string("c\n") + id, nullptr), RequestBook::Admission::kRepeat) << id;
}

TEST(RequestBook, CancelMarksQueuedAndInterruptsRunning) {
  RequestBook book(ServiceLimits{});
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  book.enqueue(job("run", 1, deadline));
  book.enqueue(job("wait", 0, deadline));
  std::optional<Work> running = book.next();
  ASSERT_TRUE(running);
  EXPECT_FALSE(running->cancelled);
  book.cancel("c\nrun");
  book.cancel("c\nwait");
  EXPECT_TRUE(running->interrupt->load());
  std::optional<Work> queued = book.next();
  ASSERT_TRUE(queued);
  EXPECT_TRUE(queued->cancelled);
  const std::optional<FinalReply> answer = answer_without_running(*queued, Clock::now());
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, idl::ReplyStatus::kCancelled);
  EXPECT_EQ(answer->plan.message, "cancelled before it ran");
}

TEST(RequestBook, QueuedPastItsDeadlineIsATimeoutUnplanned) {
  RequestBook book(ServiceLimits{});
  const auto now = Clock::now();
  book.enqueue(job("late", 0, now - std::chrono::milliseconds(1)));
  book.enqueue(job("fine", 0, now + std::chrono::seconds(5)));
  std::optional<Work> late = book.next();
  const std::optional<FinalReply> answer = answer_without_running(*late, now);
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, idl::ReplyStatus::kTimeout);
  EXPECT_EQ(answer->plan.status, planner::PlanStatus::kTimeout);
  std::optional<Work> fine = book.next();
  EXPECT_FALSE(answer_without_running(*fine, now));
  fine->job.problem.collision.time_limit_s = 100.0;
  EXPECT_NEAR(search_time_limit(fine->job, now), 5.0, 1e-6);  // the time left, not its own 100 s
  fine->job.problem.collision.time_limit_s = 1.0;
  EXPECT_EQ(search_time_limit(fine->job, now), 1.0);
}

// Timeout only replaces "no plan"; a plan keeps its status (a collision stays visible).
TEST(RequestBook, SettledStatusKeepsPlansAndMarksInterruptions) {
  FinalReply none = reply_to("c", "r", "");
  none.plan.status = planner::PlanStatus::kSolverFailed;
  none.plan.message = "no incumbent";
  settle_status(none, true, false);
  EXPECT_EQ(none.status, idl::ReplyStatus::kTimeout);
  EXPECT_EQ(none.plan.message, "the deadline passed before any plan was found: no incumbent");

  FinalReply abandoned = reply_to("c", "r", "");  // PlanOptions::interrupted past the deadline
  abandoned.plan.status = planner::PlanStatus::kSolverFailed;
  abandoned.plan.message = "interrupted";
  settle_status(abandoned, true, false);
  EXPECT_EQ(abandoned.status, idl::ReplyStatus::kTimeout);
  EXPECT_EQ(abandoned.plan.message,
            "planning was abandoned 1 s past the deadline, before a checked plan was ready");

  FinalReply collision = reply_to("c", "r", "");
  collision.plan.status = planner::PlanStatus::kCollision;
  collision.plan.vehicles.emplace_back();
  settle_status(collision, true, false);
  EXPECT_EQ(collision.status, idl::ReplyStatus::kCollision);

  FinalReply invalid = reply_to("c", "r", "");
  invalid.plan.status = planner::PlanStatus::kInvalid;
  settle_status(invalid, true, false);
  EXPECT_EQ(invalid.status, idl::ReplyStatus::kInvalid);

  FinalReply interrupted = reply_to("c", "r", "");
  interrupted.plan.status = planner::PlanStatus::kOptimal;
  interrupted.plan.vehicles.emplace_back();
  settle_status(interrupted, false, true);
  EXPECT_EQ(interrupted.status, idl::ReplyStatus::kCancelled);
}

// stop(): running jobs are interrupted, queued ones come out cancelled, then next() ends.
TEST(RequestBook, StopDrainsTheQueueAsCancelled) {
  RequestBook book(ServiceLimits{});
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  book.enqueue(job("a", 0, deadline));
  book.enqueue(job("b", 0, deadline));
  std::optional<Work> running = book.next();
  book.stop();
  EXPECT_TRUE(running->interrupt->load());
  std::optional<Work> drained = book.next();
  ASSERT_TRUE(drained);
  EXPECT_TRUE(drained->cancelled);
  EXPECT_FALSE(book.next());
  // A worker blocked in next() wakes at stop().
  RequestBook idle(ServiceLimits{});
  std::thread worker([&] { EXPECT_FALSE(idle.next()); });
  idle.stop();
  worker.join();
}

TEST(RequestBook, LoadChangesAreSeenOnce) {
  RequestBook book(ServiceLimits{});
  EXPECT_TRUE(book.load_changed());
  EXPECT_EQ(book.published_load(), (RequestBook::Load{0, 0}));
  EXPECT_FALSE(book.load_changed());
  book.enqueue(job("a", 0, Clock::now() + std::chrono::seconds(5)));
  EXPECT_TRUE(book.load_changed());
  EXPECT_EQ(book.published_load(), (RequestBook::Load{0, 1}));
  std::optional<Work> work = book.next();
  book.release(work->job.key);
  EXPECT_TRUE(book.load_changed());  // taken and released: nothing queued any more
  EXPECT_EQ(book.published_load(), (RequestBook::Load{0, 0}));
  EXPECT_FALSE(book.load_changed());
}

// A token bucket per client: `burst` at once, then `rate` per second; clients apart. The
// counts are exact: tokens are whole requests at these times (0.1 s at 20/s is 2 tokens).
TEST(ClientRateLimit, BurstThenRatePerClient) {
  ClientRateLimit limit(20.0, 5.0);
  const Clock::time_point t0 = Clock::now();
  int allowed = 0;
  for (int i = 0; i < 10; ++i) allowed += limit.allow("a", t0);
  EXPECT_EQ(allowed, 5);              // the burst
  EXPECT_TRUE(limit.allow("b", t0));  // another client has its own bucket
  allowed = 0;
  for (int i = 0; i < 10; ++i) allowed += limit.allow("a", t0 + std::chrono::milliseconds(100));
  EXPECT_EQ(allowed, 2);  // 0.1 s at 20/s
  allowed = 0;
  for (int i = 0; i < 10; ++i) allowed += limit.allow("a", t0 + std::chrono::seconds(60));
  EXPECT_EQ(allowed, 5);  // refilled to the burst, not beyond
  ClientRateLimit unlimited(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(unlimited.allow("a", t0));
}

// Memory stays bounded however many client ids come: past kMaxClients the idle buckets go
// (a client that returns gets a full bucket, as a new one would).
TEST(ClientRateLimit, ManyClientsKeepMemoryBounded) {
  ClientRateLimit limit(1.0, 2.0);
  const Clock::time_point t0 = Clock::now();
  for (size_t c = 0; c < 3 * ClientRateLimit::kMaxClients; ++c) {
    ASSERT_TRUE(limit.allow("client-" + std::to_string(c), t0 + std::chrono::seconds(c)));
    ASSERT_LE(limit.clients(), ClientRateLimit::kMaxClients);
  }
  EXPECT_TRUE(limit.allow("client-0", t0 + std::chrono::seconds(3 * ClientRateLimit::kMaxClients)));
  EXPECT_TRUE(limit.allow("client-0", t0 + std::chrono::seconds(3 * ClientRateLimit::kMaxClients)));
  EXPECT_FALSE(limit.allow("client-0", t0 + std::chrono::seconds(3 * ClientRateLimit::kMaxClients)));
}

TEST(ReplyStatus, MapsPlanStatusesAndNamesTheServiceOnes) {
  for (int value = 0; value <= 8; ++value) {
    const auto status = static_cast<planner::PlanStatus>(value);
    EXPECT_EQ(idl::plan_status(idl::reply_status(status)), status);
    EXPECT_EQ(idl::to_string(idl::reply_status(status)), planner::to_string(status));
  }
  EXPECT_FALSE(idl::plan_status(idl::ReplyStatus::kOverloaded));
  EXPECT_EQ(idl::to_string(idl::ReplyStatus::kOverloaded), "overloaded");
  EXPECT_EQ(idl::to_string(idl::ReplyStatus::kCancelled), "cancelled");
  EXPECT_EQ(idl::to_string(static_cast<idl::ReplyStatus>(42)), "unknown (42)");
}

}  // namespace
}  // namespace snapplan::server
