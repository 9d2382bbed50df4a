// The DDS service with real processes on loopback: snapplan-server child processes and
// snapplan::Client callers in this process. Plans through the server equal offline plans
// bit for bit; bad requests get `invalid` with reasons and the server keeps serving; a
// repeated request id gets the stored final reply; concurrent clients each get exactly
// one final reply per request; with two servers each request is solved once, and a server
// killed by SIGKILL is failed over; SIGTERM stops a server cleanly (exit code 0).
#include "snapplan/client/client.h"
#include "snapplan/planner/keyframe_planner.h"
#include "snapplan/planner/problem_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace snapplan {
namespace {

// Distinct domains per test process, so concurrent runs do not meet: one for the
// single-server cases, one for the two-server ones.
uint32_t test_domain() { return 100 + static_cast<uint32_t>(getpid() % 60); }
uint32_t pair_domain() { return 160 + static_cast<uint32_t>(getpid() % 60); }
uint32_t small_domain() { return 40 + static_cast<uint32_t>(getpid() % 60); }

// Every server spawned, killed if this process terminates abnormally (an orphan server
// would hold CTest's output pipe open until its timeout).
std::vector<pid_t>& spawned() {
  static std::vector<pid_t> pids;
  return pids;
}
[[noreturn]] void kill_servers_and_abort() {
  for (pid_t pid : spawned()) kill(pid, SIGKILL);
  std::abort();
}

// A snapplan-server child process, its stderr (the request log) into `log`.
pid_t spawn_server(uint32_t domain, const std::string& id, const std::string& log, int workers = 2, int queue = 64) {
  const std::string d = std::to_string(domain), w = std::to_string(workers), q = std::to_string(queue);
  const char* argv[] = {SNAPPLAN_SERVER_PATH, "--domain", d.c_str(), "--server-id", id.c_str(), "--workers", w.c_str(),
                        "--queue", q.c_str(), nullptr};
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, SNAPPLAN_SERVER_PATH, &files, nullptr, const_cast<char**>(argv), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  spawned().push_back(pid);
  std::set_terminate(kill_servers_and_abort);
  return pid;
}

// SIGTERM, and the exit status within 5 s (−1: still running, then killed).
int stop_server(pid_t pid) {
  kill(pid, SIGTERM);
  int status = 0;
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

// Kills the server at scope exit if a failed assertion left it running (an orphan server
// would hold the test's output open and answer the next run).
struct KillAtExit {
  pid_t pid;
  ~KillAtExit() {
    if (pid > 0 && waitpid(pid, nullptr, WNOHANG) == 0) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
  }
};

// `clients` clients ("<prefix>-<c>") on threads, each planning `problem` `calls` times in a
// row: every result, in no particular order.
std::vector<client::CallResult> call_concurrently(uint32_t domain, const std::string& prefix, int clients, int calls,
                                                  const planner::Problem& problem) {
  std::vector<std::vector<client::CallResult>> results(clients);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      client::Client client(domain, prefix + "-" + std::to_string(c));
      for (int r = 0; r < calls; ++r) results[c].push_back(client.plan(problem));
    });
  for (std::thread& t : threads) t.join();
  std::vector<client::CallResult> all;
  for (auto& list : results) std::move(list.begin(), list.end(), std::back_inserter(all));
  return all;
}

bool planned(const client::CallResult& result) { return result.replied && result.plan && result.plan->ok(); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class Service : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = spawn_server(test_domain(), "test-server", log_path()); }
  static void TearDownTestSuite() {
    EXPECT_EQ(stop_server(server_), 0) << "the server did not stop cleanly on SIGTERM:\n" << read_text(log_path());
  }
  static std::string log_path() { return ::testing::TempDir() + "/snapplan-server-" + std::to_string(getpid()) + ".log"; }
  static pid_t server_;
};
pid_t Service::server_ = 0;

void expect_same_trajectories(const planner::Plan& a, const planner::Plan& b, const std::string& what) {
  ASSERT_EQ(a.status, b.status) << what << ": " << b.message;
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size()) << what;
  for (size_t v = 0; v < a.vehicles.size(); ++v)
    for (int axis = 0; axis < planner::kAxisCount; ++axis)
      for (int w = 0; w < a.vehicles[v].axes[axis].segment_count(); ++w)
        EXPECT_EQ(a.vehicles[v].axes[axis].coefficients(w), b.vehicles[v].axes[axis].coefficients(w)) << what;
}

TEST_F(Service, PlansThroughTheServerEqualOfflinePlansBitForBit) {
  client::Client client(test_domain(), "round-trip");
  for (const auto& entry : std::filesystem::directory_iterator(SNAPPLAN_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const planner::ProblemReadResult read = planner::read_problem_file(entry.path());
    ASSERT_TRUE(read.problem) << entry.path();
    const client::CallResult result = client.plan(*read.problem);
    ASSERT_TRUE(result.replied && result.plan) << entry.path() << ": " << result.error;
    EXPECT_EQ(result.server_id, "test-server");
    expect_same_trajectories(planner::plan_keyframes(*read.problem), *result.plan, entry.path().string());
  }
}

// Invalid problems (built in code, past the file reader) and a deadline out of range get
// status invalid with the field named; the next valid request is planned.
TEST_F(Service, BadRequestsAreInvalidAndTheServerKeepsServing) {
  client::Client client(test_domain(), "bad-requests");
  planner::Problem problem = planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  planner::Problem backwards = problem;
  backwards.vehicles[0].keyframes[1].time = -1.0;
  const client::CallResult invalid = client.plan(backwards);
  ASSERT_TRUE(invalid.replied && invalid.plan) << invalid.error;
  EXPECT_EQ(invalid.status, static_cast<int>(planner::PlanStatus::kInvalid));
  ASSERT_FALSE(invalid.plan->errors.empty());
  EXPECT_EQ(invalid.plan->errors.front().path, "vehicles[0].keyframes[1].t");
  const client::CallResult past = client.plan(problem, {.deadline_s = -1.0});
  ASSERT_TRUE(past.replied && past.plan);
  EXPECT_EQ(past.status, static_cast<int>(planner::PlanStatus::kInvalid));
  EXPECT_EQ(past.plan->errors.front().path, "deadline_s");
  const client::CallResult good = client.plan(problem);
  ASSERT_TRUE(good.replied && good.plan);
  EXPECT_EQ(good.status, static_cast<int>(planner::PlanStatus::kOptimal));
}

// The same request id twice: the second answer is the stored final reply (the same solve
// time to the last bit: not a second solve).
TEST_F(Service, RepeatedRequestIdGetsTheSameFinalReply) {
  client::Client client(test_domain(), "repeat");
  const planner::Problem problem = planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem.value();
  const client::CallResult first = client.plan(problem, {.request_id = "same-id"});
  const client::CallResult second = client.plan(problem, {.request_id = "same-id"});
  ASSERT_TRUE(first.plan && second.plan);
  EXPECT_EQ(first.plan->solve_time_s, second.plan->solve_time_s);
  expect_same_trajectories(*first.plan, *second.plan, "repeat");
}

// 4 clients × 50 requests at once: every request gets its own final reply, correct.
TEST_F(Service, ConcurrentClientsEachGetEveryReply) {
  const planner::Problem problem = planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  const planner::Plan offline = planner::plan_keyframes(problem);
  const auto results = call_concurrently(test_domain(), "concurrent", 4, 50, problem);
  const auto answered = std::count_if(results.begin(), results.end(), [&](const client::CallResult& result) {
    return planned(result) &&
           result.plan->vehicles[0].axes[0].coefficients(0) == offline.vehicles[0].axes[0].coefficients(0);
  });
  EXPECT_EQ(answered, 200);
}

// A server with one worker and a queue of one, under 8 concurrent clients: the queue never
// grows past its bound — some requests are refused at once with `overloaded` (100) — and
// every request still gets exactly one final reply, a plan or that refusal.
TEST(SmallServer, FullQueueAnswersOverloaded) {
  const std::string log = ::testing::TempDir() + "/snapplan-small-" + std::to_string(getpid()) + ".log";
  const pid_t server = spawn_server(small_domain(), "small", log, 1, 1);
  const KillAtExit guard{server};
  const planner::Problem problem = planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem.value();
  const auto results = call_concurrently(small_domain(), "small", 8, 5, problem);
  const auto plans = std::count_if(results.begin(), results.end(), planned);
  const auto overloaded = std::count_if(results.begin(), results.end(), [](const client::CallResult& result) {
    return result.replied && result.status == 100;
  });
  const auto other = static_cast<long>(results.size()) - plans - overloaded;
  EXPECT_EQ(plans + overloaded, 40);
  EXPECT_EQ(other, 0);
  EXPECT_GT(overloaded, 0);
  EXPECT_GT(plans, 0);
  EXPECT_EQ(stop_server(server), 0);
}

// Two servers on one domain: requests from 4 clients are each solved by exactly one server
// (every request id appears once in the two request logs together), and both servers share
// the work. Then one server dies by SIGKILL: the client's attempt on it times out, and the
// same request succeeds on the other.
TEST(TwoServers, EachRequestIsSolvedOnceAndFailoverWorks) {
  const std::string dir = ::testing::TempDir() + "/snapplan-pair-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const pid_t a = spawn_server(pair_domain(), "a-server", dir + "/a.log");
  const pid_t b = spawn_server(pair_domain(), "b-server", dir + "/b.log");
  const KillAtExit guard_a{a}, guard_b{b};
  const planner::Problem problem = planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  const auto results = call_concurrently(pair_domain(), "pair", 4, 25, problem);
  EXPECT_EQ(std::count_if(results.begin(), results.end(), planned), 100);

  // Failover: a-server (the tie-break choice of two idle servers) is killed; b answers.
  kill(a, SIGKILL);
  waitpid(a, nullptr, 0);
  client::Client client(pair_domain(), "failover");
  const client::CallResult result = client.plan(problem, {.attempt_timeout = std::chrono::milliseconds(1000)});
  ASSERT_TRUE(result.replied && result.plan) << result.error;
  EXPECT_EQ(result.server_id, "b-server");
  EXPECT_EQ(stop_server(b), 0);

  const std::string logs = read_text(dir + "/a.log") + read_text(dir + "/b.log");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 25; ++r) {
      std::string line = "-";  // built in steps: GCC 12 warns falsely on one long concatenation
      line += std::to_string(r);
      line += " from pair-";
      line += std::to_string(c);
      line += ":";
      size_t count = 0;
      for (size_t at = logs.find(line); at != std::string::npos; at = logs.find(line, at + 1)) ++count;
      EXPECT_EQ(count, 1u) << line;
    }
}

}  // namespace
}  // namespace snapplan
