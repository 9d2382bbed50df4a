// The DDS service with real processes on loopback: snapplan-server child processes,
// snapplan::Client callers in this process and the snapplan command line. Plans through the
// server equal offline plans bit for bit, and `snapplan call` writes the file `snapplan plan`
// writes; bad requests (validation classes, too large, bad deadline, a newer client's enum
// value, sent raw) get `invalid` with reasons and the server keeps serving; a repeated
// request id gets the stored final reply; 8 concurrent clients × 200 requests each get
// exactly one final reply per request; incumbents stream before the final reply; a tight
// deadline is met; cancellation and SIGTERM interrupt a running search (`cancelled`); with
// two servers each request is solved once, and a server killed by SIGKILL mid-request is
// failed over; SIGTERM stops a server cleanly (exit code 0).
#include "scenarios.h"
#include "snapplan/client/client.h"
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

extern char** environ;

namespace snapplan {
namespace {

// Distinct domains per test process, so concurrent runs do not meet: one for the
// single-server cases, one for the two-server ones.
uint32_t test_domain() { return 100 + static_cast<uint32_t>(getpid() % 60); }
uint32_t pair_domain() { return 160 + static_cast<uint32_t>(getpid() % 60); }
uint32_t small_domain() { return 40 + static_cast<uint32_t>(getpid() % 60); }
uint32_t order_domain() { return 1 + static_cast<uint32_t>(getpid() % 39); }
uint32_t stop_domain() { return 220 + static_cast<uint32_t>(getpid() % 12); }

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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

// A snapplan-server child process, its stderr (the request log) into `log`; `extra` options
// after the others.
pid_t spawn_server(uint32_t domain, const std::string& id, const std::string& log, int workers = 2,
                   int queue = 64, int max_keyframes = 100000, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> arguments = {SNAPPLAN_SERVER_PATH,
                                        "--domain",
                                        std::to_string(domain),
                                        "--server-id",
                                        id,
                                        "--workers",
                                        std::to_string(workers),
                                        "--queue",
                                        std::to_string(queue),
                                        "--max-keyframes",
                                        std::to_string(max_keyframes)};
  arguments.insert(arguments.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& argument : arguments) argv.push_back(argument.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, SNAPPLAN_SERVER_PATH, &files, nullptr, argv.data(), environ), 0);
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
std::vector<client::CallResult> call_concurrently(uint32_t domain, const std::string& prefix, int clients,
                                                  int calls, const planner::Problem& problem) {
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

// A long obstacle search, streamed: constructed once it is running on a worker (its first
// incumbent arrived, or its final reply); `final_reply` is its one final reply.
class RunningSearch {
 public:
  RunningSearch(client::Client& client, const planner::Problem& problem, client::CallOptions options) {
    options.stream = true;
    id = client.plan_async(problem, options, [this](const client::CallResult& reply) {
      if (!started_.exchange(true)) running_.set_value();
      if (reply.is_final) final_.set_value(reply);
    });
    running_.get_future().wait();
  }
  client::CallResult final_reply() { return final_.get_future().get(); }
  std::string id;

 private:
  std::atomic<bool> started_{false};
  std::promise<void> running_;
  std::promise<client::CallResult> final_;
};

// forest.json's reply at a deadline: its best plan so far, `timeout` — or `collision` when
// that plan clips a pillar between two of its 150 steps over 28 m (the FCL check says so).
bool best_plan_at_deadline(const client::CallResult& result) {
  return result.replied && result.plan && !result.plan->vehicles.empty() &&
         (result.status == idl::ReplyStatus::kTimeout || result.status == idl::ReplyStatus::kCollision);
}

// Sanitizer builds run the planner 10–100 times slower (the FCL check most): time slacks
// are stated for release builds only.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class Service : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = spawn_server(test_domain(), "test-server", log_path(), 2, 64, kMaxKeyframes);
  }
  static constexpr int kMaxKeyframes = 50;
  static void TearDownTestSuite() {
    EXPECT_EQ(stop_server(server_), 0) << "the server did not stop cleanly on SIGTERM:\n"
                                       << read_text(log_path());
  }
  static std::string log_path() {
    return ::testing::TempDir() + "/snapplan-server-" + std::to_string(getpid()) + ".log";
  }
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

// The server's longest deadline (60 s), the examples' longest collision.time_limit_s: a
// served search gets the time an offline one does, so neither is cut by the clock where the
// other is not (a search the clock cuts returns `timeout`, however fast the machine).
constexpr double kExampleDeadline = 60.0;
const client::CallOptions kAsLongAsOffline{.timeout = std::chrono::milliseconds(kSanitized ? 600000 : 120000),
                                           .deadline_s = kExampleDeadline};

TEST_F(Service, PlansThroughTheServerEqualOfflinePlansBitForBit) {
  client::Client client(test_domain(), "round-trip");
  for (const auto& entry : std::filesystem::directory_iterator(SNAPPLAN_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const planner::ProblemReadResult read = planner::read_problem_file(entry.path());
    ASSERT_TRUE(read.problem) << entry.path();
    const client::CallResult result = client.plan(*read.problem, kAsLongAsOffline);
    ASSERT_TRUE(result.replied && result.plan) << entry.path() << ": " << result.error;
    EXPECT_EQ(result.server_id, "test-server");
    expect_same_trajectories(planner::plan_keyframes(*read.problem), *result.plan, entry.path().string());
  }
}

// The same request id twice: the second answer is the stored final reply (the same solve
// time to the last bit: not a second solve).
TEST_F(Service, RepeatedRequestIdGetsTheSameFinalReply) {
  client::Client client(test_domain(), "repeat");
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem.value();
  const client::CallResult first = client.plan(problem, {.request_id = "same-id"});
  const client::CallResult second = client.plan(problem, {.request_id = "same-id"});
  ASSERT_TRUE(first.plan && second.plan);
  EXPECT_EQ(first.plan->solve_time_s, second.plan->solve_time_s);
  expect_same_trajectories(*first.plan, *second.plan, "repeat");
}

// 8 clients × 200 requests at once: every request gets exactly one final reply, the right
// plan, and the server's log has exactly one line for each request id (none solved twice).
TEST_F(Service, EightClientsTimesTwoHundredRequestsEachGetOneFinalReply) {
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  const planner::Plan offline = planner::plan_keyframes(problem);
  const auto results = call_concurrently(test_domain(), "eight", 8, 200, problem);
  const auto answered = std::count_if(results.begin(), results.end(), [&](const client::CallResult& result) {
    return planned(result) &&
           result.plan->vehicles[0].axes[0].coefficients(0) == offline.vehicles[0].axes[0].coefficients(0);
  });
  EXPECT_EQ(answered, 1600);
  std::set<std::string> ids;
  for (const client::CallResult& result : results) ids.insert(result.request_id);
  EXPECT_EQ(ids.size(), 1600u);
  std::map<std::string, int> lines;  // the server logs a request before replying to it
  std::istringstream log(read_text(log_path()));
  for (std::string line; std::getline(log, line);)
    if (line.rfind("request eight-", 0) == 0) ++lines[line.substr(8, line.find(' ', 8) - 8)];
  EXPECT_EQ(lines.size(), 1600u);
  for (const std::string& id : ids) EXPECT_EQ(lines[id], 1) << id;
}

// The wall-clock fields of a plan file (solve and search times) removed: what must be equal.
nlohmann::json without_timings(nlohmann::json json) {
  if (json.is_object()) {
    for (const char* key : {"solve_time_s", "time_s", "time_to_first_s", "time_to_optimal_s"})
      json.erase(key);
    for (auto& item : json.items()) item.value() = without_timings(item.value());
  } else if (json.is_array()) {
    for (auto& element : json) element = without_timings(element);
  }
  return json;
}

// The note "; N axis solution(s) mapped from an earlier nondimensional solve (…)" removed.
std::string without_reuse_note(std::string message) {
  const size_t at = message.find(" axis solution(s) mapped from an earlier nondimensional solve");
  if (at == std::string::npos) return message;
  const size_t start = message.rfind("; ", at), end = message.find(';', at);
  message.erase(start, (end == std::string::npos ? message.size() : end) - start);
  return message;
}

int run_command(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `snapplan call` and `snapplan plan`, as processes, write the same plan file for every
// example: equal JSON, every number to the last bit (the server writes the file with the
// same writer from the same plan), once the wall-clock times are removed; and the same exit
// code (3 for a plan written for diagnosis).
TEST_F(Service, CallWritesThePlanFileThatPlanWrites) {
  const std::string dir = ::testing::TempDir() + "/snapplan-call-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  int examples = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SNAPPLAN_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const std::string problem = entry.path().string(), stem = entry.path().stem().string();
    const std::string offline = dir + "/" + stem + ".plan.json", served = dir + "/" + stem + ".call.json";
    const int plan_code = run_command(std::string(SNAPPLAN_CLI_PATH) + " plan '" + problem + "' -o '" +
                                      offline + "' >/dev/null 2>&1");
    const int call_code = run_command(
        std::string(SNAPPLAN_CLI_PATH) + " call '" + problem + "' -d " + std::to_string(test_domain()) +
        " --deadline " + std::to_string(kExampleDeadline) + " --timeout " +
        std::to_string(kAsLongAsOffline.timeout.count() / 1000) + " -o '" + served + "' >/dev/null 2>&1");
    EXPECT_EQ(call_code, plan_code) << stem;
    const nlohmann::json a = nlohmann::json::parse(read_text(offline), nullptr, false);
    const nlohmann::json b = nlohmann::json::parse(read_text(served), nullptr, false);
    ASSERT_FALSE(a.is_discarded()) << offline;
    ASSERT_FALSE(b.is_discarded()) << served;
    // What may differ besides: how it was solved — a server's planner may map an earlier
    // request's nondimensional solution (§6.2.2) instead of factorising, which `statistics`
    // and a note appended to `message` record; the trajectories are the same bits.
    for (const nlohmann::json& change : nlohmann::json::diff(without_timings(a), without_timings(b))) {
      const std::string path = change["path"];
      if (path == "/message")
        EXPECT_EQ(without_reuse_note(a["message"]), without_reuse_note(b["message"])) << stem;
      else
        EXPECT_EQ(path.rfind("/statistics/", 0), 0u) << stem << ": " << change.dump();
    }
    ++examples;
  }
  EXPECT_GE(examples, 10);
}

// --require-feasible and --fit-limits MARGIN travel in the request (require_feasible,
// fit_margin): the server answers what `snapplan plan` answers, status, exit code and
// trajectory alike.
TEST_F(Service, FlyabilityOptionsTravelInTheRequest) {
  const std::string dir = ::testing::TempDir() + "/snapplan-flyable-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string problem = std::string(SNAPPLAN_EXAMPLES_DIR) + "/too_fast.json";
  const std::pair<std::string, int> cases[] = {{"--require-feasible", 6},
                                               {"--fit-limits 0.9 --require-feasible", 0}};
  for (const auto& [options, expected] : cases) {
    const std::string offline = dir + "/plan.json", served = dir + "/call.json";
    EXPECT_EQ(run_command(std::string(SNAPPLAN_CLI_PATH) + " plan '" + problem + "' " + options + " -o '" +
                          offline + "' >/dev/null 2>&1"),
              expected)
        << options;
    EXPECT_EQ(run_command(std::string(SNAPPLAN_CLI_PATH) + " call '" + problem + "' " + options + " -d " +
                          std::to_string(test_domain()) + " -o '" + served + "' >/dev/null 2>&1"),
              expected)
        << options;
    const nlohmann::json a = nlohmann::json::parse(read_text(offline), nullptr, false);
    const nlohmann::json b = nlohmann::json::parse(read_text(served), nullptr, false);
    ASSERT_FALSE(a.is_discarded() || b.is_discarded()) << options;
    EXPECT_EQ(b["status"], expected == 6 ? "unflyable" : "optimal") << options;
    EXPECT_EQ(a["status"], b["status"]) << options;
    EXPECT_EQ(a["vehicles"][0]["segments"], b["vehicles"][0]["segments"]) << options;
    EXPECT_EQ(a["vehicles"][0]["feasibility"]["verdict"], b["vehicles"][0]["feasibility"]["verdict"])
        << options;
  }
}

// `snapplan call --stream` reports each better incumbent on stderr as it arrives, then the
// summary; the plan file is written as without it.
TEST_F(Service, CallStreamReportsIncumbents) {
  const std::string dir = ::testing::TempDir() + "/snapplan-stream-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const int code = run_command(std::string(SNAPPLAN_CLI_PATH) +
                               " call " SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json --stream -d " +
                               std::to_string(test_domain()) + " -o " + dir + "/plan.json >" + dir +
                               "/out.txt 2>" + dir + "/err.txt");
  EXPECT_EQ(code, 0) << read_text(dir + "/err.txt");
  EXPECT_NE(read_text(dir + "/err.txt").find("incumbent 1: cost "), std::string::npos)
      << read_text(dir + "/err.txt");
  EXPECT_NE(read_text(dir + "/out.txt").find("planned by server test-server"), std::string::npos);
  EXPECT_TRUE(planner::read_plan_file(dir + "/plan.json").plan);
}

// Requests as a broken or newer client may send them, written raw to the request topic: each
// gets `invalid` naming the field; then a good one is planned.
class RawRequester {
 public:
  explicit RawRequester(uint32_t domain)
      : participant_(domain),
        topics_(participant_),
        requests_(idl::create_writer(participant_, topics_.request.get(),
                                     {.partition = idl::client_partition("raw")})),
        replies_(idl::create_reader(
            participant_, topics_.reply.get(),
            {.depth = 1024, .durable = true, .partition = idl::client_partition("raw")})) {}

  // The final reply's status and first reason path; status −1 when none came in 10 s.
  std::pair<int, std::string> send(idl::Sample<snapplan_msg_PlanRequest>& request) {
    const std::string id = request->request_id;
    request->client_id = dds_string_dup("raw");
    // The server's reply writer for "raw" comes with its first reply (transient-local).
    if (!idl::wait_for_readers(requests_.get(), 1, std::chrono::seconds(10))) return {-1, "not matched"};
    std::pair<int, std::string> answer{-1, ""};
    const auto end = Clock::now() + std::chrono::seconds(10);
    for (auto next_send = Clock::now(); answer.first < 0 && Clock::now() < end;) {
      if (Clock::now() >= next_send)
        dds_write(requests_.get(), request.get()), next_send = Clock::now() + std::chrono::seconds(1);
      idl::take_each<snapplan_msg_PlanReply>(replies_.get(), [&](const snapplan_msg_PlanReply& reply) {
        if (!reply.is_final || std::string(reply.client_id) != "raw" || id != reply.request_id) return;
        answer = {reply.status, reply.reasons._length > 0 ? reply.reasons._buffer[0].path : ""};
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return answer;
  }

 private:
  idl::Participant participant_;
  idl::ServiceTopics topics_;
  idl::Entity requests_, replies_;
};

// A peer that answers every request at once, before the server, with final replies of its
// own: one under its own server id, one under the addressed server's id but with the plan
// of another problem (three_keyframes' two segments for three_hoops' seven). The client
// takes neither: its plan is the server's (the attack: 3 of 3 clients wrote the
// forged plan).
class Forger {
 public:
  Forger(uint32_t domain, planner::Plan forged)
      : participant_(domain),
        topics_(participant_),
        requests_(idl::create_reader(participant_, topics_.request.get(),
                                     {.partition = idl::kEveryClientPartition})),
        replies_(participant_, topics_.reply.get()),
        forged_(std::move(forged)),
        thread_([this] { run(); }) {}
  ~Forger() {
    stop_ = true;
    thread_.join();
  }
  int sent() const { return sent_; }
  bool matched() {
    return idl::wait_for_writers(requests_.get(), 1, std::chrono::seconds(10)) &&
           idl::wait_for_readers(replies_.of("forged")->get(), 1, std::chrono::seconds(10));
  }

 private:
  void run() {
    while (!stop_) {
      idl::take_each<snapplan_msg_PlanRequest>(requests_.get(), [&](const snapplan_msg_PlanRequest& request) {
        for (const std::string& server : {std::string("impostor"), std::string(request.server_id)}) {
          idl::Sample<snapplan_msg_PlanReply> reply(&snapplan_msg_PlanReply_desc);
          idl::fill_reply(forged_, *reply);
          reply->request_id = dds_string_dup(request.request_id);
          reply->client_id = dds_string_dup(request.client_id);
          reply->server_id = dds_string_dup(server.c_str());
          reply->is_final = true;
          if (dds_write(replies_.of(request.client_id)->get(), reply.get()) == DDS_RETCODE_OK) ++sent_;
        }
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  idl::Participant participant_;
  idl::ServiceTopics topics_;
  idl::Entity requests_;
  idl::ReplyWriters replies_;  // into the client's partition: no DDS Security stops it here
  planner::Plan forged_;
  std::atomic<bool> stop_{false};
  std::atomic<int> sent_{0};
  std::thread thread_;
};

TEST_F(Service, ForgedRepliesAreNotTaken) {
  const planner::Problem hoops =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem.value();
  const planner::Plan forged = planner::plan_keyframes(
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value());
  ASSERT_TRUE(forged.ok());
  Forger forger(test_domain(), forged);
  client::Client client(test_domain(), "forged");
  ASSERT_TRUE(forger.matched());  // it sees the client's request and the client its replies
  const client::CallResult result = client.plan(hoops);
  ASSERT_TRUE(result.replied && result.plan) << result.error;
  EXPECT_EQ(result.server_id, "test-server");
  expect_same_trajectories(planner::plan_keyframes(hoops), *result.plan, "three_hoops past a forger");
  EXPECT_GE(forger.sent(), 2);  // the forger did answer (before the server, or the test shows nothing)
}

TEST_F(Service, BadRequestsAreInvalidAndTheServerKeepsServing) {
  const planner::Problem good =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/obstacles_wall_and_pillar.json").problem.value();
  struct Case {
    std::string name, path;
    std::function<void(planner::Problem&)> problem;
    std::function<void(snapplan_msg_PlanRequest&)> request;
  };
  const std::vector<Case> cases = {
      {"backwards keyframe time", "vehicles[0].keyframes[1].t",
       [](planner::Problem& p) { p.vehicles[0].keyframes[1].time = -1.0; }, nullptr},
      {"too few coefficients", "basis.coefficients", [](planner::Problem& p) { p.basis.coefficients = 3; },
       nullptr},
      {"unknown vehicle model", "vehicles[0].model",
       [](planner::Problem& p) { p.vehicles[0].model = "zeppelin"; }, nullptr},
      {"keyframe inside an obstacle", "vehicles[0].keyframes[0].position",
       [](planner::Problem& p) {
         p.obstacles[0].shape = p.obstacles[0].shape.translated({-1.15, 0.0, 0.0});
       },
       nullptr},
      {"duplicate obstacle id", "obstacles[1].id",
       [](planner::Problem& p) { p.obstacles[1].id = p.obstacles[0].id; }, nullptr},
      {"negative collision margin", "collision.margin",
       [](planner::Problem& p) { p.collision.margin = -1.0; }, nullptr},
      {"a team rule naming an unknown vehicle", "team.separations[0].vehicles[1]",
       [](planner::Problem& p) {
         p.vehicles.push_back(p.vehicles[0]);
         p.vehicles[1].id = "second";
         for (planner::Keyframe& k : p.vehicles[1].keyframes) *k.fixed[1][0] += 5.0;
         p.team.separations = {{{"quad", "nobody"}, 1.0, std::nullopt, std::nullopt}};
       },
       nullptr},
      {"a negative weight", "vehicles[0].weight", nullptr,
       [](snapplan_msg_PlanRequest& r) { r.vehicles._buffer[0].weight = -1.0; }},
      {"too large", "vehicles",
       [](planner::Problem& p) {
         auto& keyframes = p.vehicles[0].keyframes;
         const planner::Keyframe last = keyframes.back();
         keyframes.pop_back();
         for (int k = 1; k < kMaxKeyframes + 5; ++k) {
           planner::Keyframe middle = last;
           middle.time = k * 0.01;
           keyframes.push_back(middle);
         }
         keyframes.push_back(last);
         keyframes.back().time = 10.0;
       },
       nullptr},
      {"deadline in the past", "deadline_s", nullptr,
       [](snapplan_msg_PlanRequest& r) { r.deadline_s = -1.0; }},
      {"deadline past the maximum", "deadline_s", nullptr,
       [](snapplan_msg_PlanRequest& r) { r.deadline_s = 1e9; }},
      {"a newer client's time method", "time.method", nullptr,
       [](snapplan_msg_PlanRequest& r) { r.time.method = 9; }},
      {"a ragged obstacle", "obstacles[1].polytope", nullptr,
       [](snapplan_msg_PlanRequest& r) { r.obstacles._buffer[1].offsets._length = 5; }},
      {"no request id", "request_id", nullptr,
       [](snapplan_msg_PlanRequest& r) { dds_string_free(r.request_id), r.request_id = dds_string_dup(""); }},
  };
  RawRequester raw(test_domain());
  int n = 0;
  for (const Case& c : cases) {
    planner::Problem problem = good;
    if (c.problem) c.problem(problem);
    idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
    idl::fill_request(problem, *request);
    request->server_id = dds_string_dup("");
    request->request_id =
        dds_string_dup(("raw-" + std::to_string(getpid()) + "-" + std::to_string(n++)).c_str());
    if (c.request) c.request(*request);
    const auto [status, path] = raw.send(request);
    EXPECT_EQ(status, static_cast<int>(planner::PlanStatus::kInvalid)) << c.name;
    EXPECT_EQ(path, c.path) << c.name;
  }
  idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
  idl::fill_request(good, *request);
  request->server_id = dds_string_dup("");
  request->request_id = dds_string_dup(("raw-good-" + std::to_string(getpid())).c_str());
  EXPECT_EQ(raw.send(request).first, static_cast<int>(planner::PlanStatus::kOptimal));
}

// The obstacle search's incumbents stream as intermediate replies, numbered, each the
// trajectory the offline search finds at that point (its cost to the last bit: the search
// is deterministic) with a bound no higher than its cost, all before the one final reply,
// whose plan is the last of them.
TEST_F(Service, IncumbentsStreamBeforeTheOneFinalReply) {
  const planner::Problem problem = scenarios::four_obstacles(24);
  std::vector<double> offline;
  const planner::Plan plan = planner::plan_keyframes(
      problem,
      {.on_incumbent = [&](const planner::IncumbentPlan& i) { offline.push_back(i.plans.front().cost); }});
  ASSERT_GE(offline.size(), 2u);
  client::Client client(test_domain(), "stream");
  std::vector<client::CallResult> replies;
  std::promise<void> ended;
  client.plan_async(problem, {.stream = true}, [&](const client::CallResult& reply) {
    replies.push_back(reply);
    if (reply.is_final) ended.set_value();
  });
  ended.get_future().wait();
  ASSERT_EQ(replies.size(), offline.size() + 1);
  for (size_t i = 0; i < offline.size(); ++i) {
    ASSERT_FALSE(replies[i].is_final);
    EXPECT_EQ(replies[i].incumbent, static_cast<int>(i) + 1);
    EXPECT_EQ(replies[i].status, idl::ReplyStatus::kFeasible);
    ASSERT_TRUE(replies[i].plan && replies[i].plan->vehicles.size() == 1u);
    EXPECT_EQ(replies[i].plan->vehicles[0].cost, offline[i]) << i;
    EXPECT_LE(replies[i].bound, offline[i] * (1 + 1e-9));  // of the restriction then searched
  }
  const client::CallResult& final_reply = replies.back();
  ASSERT_TRUE(final_reply.is_final && final_reply.plan);
  EXPECT_EQ(final_reply.status, idl::ReplyStatus::kOptimal);
  EXPECT_EQ(final_reply.incumbent, static_cast<int>(offline.size()));
  expect_same_trajectories(plan, *final_reply.plan, "streamed");
  const planner::VehiclePlan& last = replies[offline.size() - 1].plan->vehicles[0];
  for (int axis = 0; axis < planner::kAxisCount; ++axis)
    EXPECT_EQ(last.axes[axis].coefficients(0), final_reply.plan->vehicles[0].axes[axis].coefficients(0));
}

// A long obstacle search (tests/support/problems/forest.json: 300 pillars, many seconds to prove)
// with a 1 s deadline replies with its best plan by the deadline plus a stated slack of
// 0.75 s (release builds): a node QP takes milliseconds, the setup 50 ms and
// the FCL check and feasibility report after the search 80 ms; the rest covers the reply and
// a loaded machine.
TEST_F(Service, ATightDeadlineIsMet) {
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
  client::Client client(test_domain(), "deadline");
  client.plan(
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value());  // matched
  const auto start = Clock::now();
  const client::CallResult result = client.plan(
      problem, {.timeout = std::chrono::milliseconds(kSanitized ? 600000 : 30000), .deadline_s = 1.0});
  const double elapsed = seconds_since(start);
  ASSERT_TRUE(result.replied && result.plan) << result.error;
  if (!kSanitized) {
    EXPECT_LE(elapsed, 1.0 + 0.75);
  }
  // With its best plan so far, the search's bound below its cost.
  EXPECT_TRUE(best_plan_at_deadline(result)) << idl::to_string(result.status) << ": " << result.plan->message;
  ASSERT_EQ(result.plan->vehicles.size(), 1u);
  EXPECT_GT(result.gap, 0.0);
  EXPECT_LT(result.bound, result.plan->vehicles[0].cost);
}

// A cancel interrupts the same long search while it runs: the final reply is `cancelled`,
// well before the search's 20 s deadline (the call's own timeout is 10 s).
// A request written in one client's partition that names another client is not taken: no
// reply reaches any partition and the server logs why. A request from the same writer under
// its own client id, written after it, is answered (so the first was read and refused). DDS
// Security makes the partition the identity's (docs/security.md); here nothing stops a peer
// writing anywhere, and the check stops slips only.
TEST_F(Service, ARequestIsTakenOnlyFromItsClientsPartition) {
  idl::Participant participant(test_domain());
  const idl::ServiceTopics topics(participant);
  const idl::Entity writer(
      idl::create_writer(participant, topics.request.get(), {.partition = idl::client_partition("owner")}));
  const idl::Entity replies(
      idl::create_reader(participant, topics.reply.get(),
                         {.depth = 64, .durable = true, .partition = idl::kEveryClientPartition}));
  ASSERT_TRUE(idl::wait_for_readers(writer.get(), 1, std::chrono::seconds(10)));
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  for (const char* client : {"impostor", "owner"}) {
    idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
    idl::fill_request(problem, *request);
    request->client_id = dds_string_dup(client);
    request->request_id = dds_string_dup((std::string(client) + "-1").c_str());
    request->server_id = dds_string_dup("test-server");
    ASSERT_EQ(dds_write(writer.get(), request.get()), DDS_RETCODE_OK);
  }
  std::set<std::string> answered;
  for (const auto end = Clock::now() + std::chrono::seconds(10);
       !answered.count("owner-1") && Clock::now() < end;) {
    idl::take_each<snapplan_msg_PlanReply>(replies.get(), [&](const snapplan_msg_PlanReply& reply) {
      // (This reader sees every client's replies, the other tests' too: without DDS Security
      // nothing stops a peer reading any partition.)
      const std::string id = reply.request_id;
      if (reply.is_final && (id == "impostor-1" || id == "owner-1")) answered.insert(id);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(answered, std::set<std::string>{"owner-1"});
  EXPECT_NE(
      read_text(log_path())
          .find(
              "request impostor-1 from client impostor: ignored, it was written in client owner's partition"),
      std::string::npos)
      << read_text(log_path());
}

// Reading a request is its worker's, not the intake's. A request whose obstacles take
// seconds to read and validate (ten hulls of 128 points, each about 250 faces to enumerate)
// and that is invalid (its last keyframe before the one it follows) is sent first, a small
// one right after by another client. The small one is answered first: before, the intake
// thread read the heavy request before it took the next, so its answer came after.
TEST_F(Service, AHeavyRequestDoesNotHoldUpTheNextOnesIntake) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  nlohmann::json problem = nlohmann::json::parse(read_text(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json"));
  for (int o = 0; o < 10; ++o) {
    nlohmann::json points = nlohmann::json::array();
    for (int p = 0; p < 128; ++p) {
      Eigen::Vector3d direction(unit(random), unit(random), unit(random));
      direction = 0.5 * direction.normalized();
      points.push_back({20.0 + 3 * o + direction.x(), 20.0 + direction.y(), 1.0 + direction.z()});
    }
    problem["obstacles"].push_back({{"id", "o" + std::to_string(o)}, {"vertices", points}});
  }
  planner::Problem heavy = planner::read_problem_text(problem.dump()).problem.value();
  auto& keyframes = heavy.vehicles[0].keyframes;
  keyframes.back().time = keyframes[1].time - 0.5;
  const planner::Problem small =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  client::Client heavy_client(test_domain(), "heavy"), small_client(test_domain(), "light");
  std::mutex mutex;
  std::vector<std::string> order;
  std::promise<client::CallResult> heavy_result;
  heavy_client.plan_async(heavy, {.timeout = std::chrono::milliseconds(60000)},
                          [&](const client::CallResult& r) {
                            if (!r.is_final) return;
                            std::lock_guard lock(mutex);
                            order.push_back("heavy");
                            heavy_result.set_value(r);
                          });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // taken by the server first
  const client::CallResult light = small_client.plan(small, {.skip_feasibility = true});
  {
    std::lock_guard lock(mutex);
    order.push_back("light");
  }
  const client::CallResult read = heavy_result.get_future().get();
  ASSERT_TRUE(light.plan && light.plan->ok()) << light.error;
  ASSERT_EQ(read.status, idl::ReplyStatus::kInvalid) << read.error;
  ASSERT_FALSE(read.plan->errors.empty());
  EXPECT_EQ(read.plan->errors[0].path, "vehicles[0].keyframes[2].t");
  EXPECT_EQ(order, (std::vector<std::string>{"light", "heavy"}));
}

TEST_F(Service, CancelInterruptsARunningSearch) {
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
  client::Client client(test_domain(), "cancel");
  RunningSearch search(client, problem, {.timeout = std::chrono::milliseconds(10000), .deadline_s = 20.0});
  EXPECT_TRUE(client.cancel(search.id));
  const client::CallResult result = search.final_reply();
  ASSERT_TRUE(result.replied) << result.error;
  EXPECT_EQ(result.status, idl::ReplyStatus::kCancelled);
  EXPECT_FALSE(client.cancel(search.id));  // ended
}

// A server with one worker and a queue of one, under 8 concurrent clients: the queue never
// grows past its bound — some requests are refused at once with `overloaded` (100) — and
// every request still gets exactly one final reply, a plan or that refusal.
TEST(SmallServer, FullQueueAnswersOverloaded) {
  const std::string log = ::testing::TempDir() + "/snapplan-small-" + std::to_string(getpid()) + ".log";
  const pid_t server = spawn_server(small_domain(), "small", log, 1, 1);
  const KillAtExit guard{server};
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_hoops.json").problem.value();
  const auto results = call_concurrently(small_domain(), "small", 8, 5, problem);
  const auto plans = std::count_if(results.begin(), results.end(), planned);
  const auto overloaded = std::count_if(results.begin(), results.end(), [](const client::CallResult& result) {
    return result.replied && result.status == idl::ReplyStatus::kOverloaded;
  });
  const auto other = static_cast<long>(results.size()) - plans - overloaded;
  EXPECT_EQ(plans + overloaded, 40);
  EXPECT_EQ(other, 0);
  EXPECT_GT(overloaded, 0);
  EXPECT_GT(plans, 0);
  EXPECT_EQ(stop_server(server), 0);
}

// One worker, busy with a long search (forest.json, 1.5 s deadline), while four requests
// queue: (priority 0, deadline 30 s), (priority 0, deadline 20 s), (priority 5, deadline
// 30 s) and one of priority 9 cancelled while queued. The worker takes them by priority, then
// the earlier deadline (the order of the log's lines); the cancelled one is answered
// `cancelled` (101) without running.
TEST(OneWorker, QueueRunsByPriorityThenDeadlineAndCancelsQueuedRequests) {
  const std::string log = ::testing::TempDir() + "/snapplan-order-" + std::to_string(getpid()) + ".log";
  const pid_t server = spawn_server(order_domain(), "order", log, 1, 8);
  const KillAtExit guard{server};
  const planner::Problem small =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  const planner::Problem forest =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
  client::Client client(order_domain(), "order");
  ASSERT_TRUE(planned(client.plan(small)));  // discovery done
  std::mutex mutex;
  std::map<std::string, client::CallResult> finals;
  std::promise<void> all_done;
  auto collect = [&](const client::CallResult& r) {
    std::lock_guard lock(mutex);
    finals[r.request_id] = r;
    if (finals.size() == 4) all_done.set_value();
  };
  RunningSearch busy(client, forest, {.deadline_s = 1.5, .request_id = "busy"});
  client.plan_async(small, {.deadline_s = 30, .priority = 0, .request_id = "low-late"}, collect);
  client.plan_async(small, {.deadline_s = 20, .priority = 0, .request_id = "low-early"}, collect);
  client.plan_async(small, {.deadline_s = 30, .priority = 5, .request_id = "high"}, collect);
  client.plan_async(small, {.deadline_s = 30, .priority = 9, .request_id = "doomed"}, collect);
  EXPECT_TRUE(client.cancel("doomed"));
  all_done.get_future().wait();
  EXPECT_TRUE(best_plan_at_deadline(busy.final_reply()));
  EXPECT_EQ(finals["doomed"].status, idl::ReplyStatus::kCancelled);
  for (const char* id : {"low-late", "low-early", "high"}) EXPECT_TRUE(planned(finals[id])) << id;
  const std::string text = read_text(log);
  const size_t busy_line = text.find("request busy "), high = text.find("request high "),
               early = text.find("request low-early "), late = text.find("request low-late ");
  ASSERT_NE(late, std::string::npos) << text;
  EXPECT_LT(busy_line, high);
  EXPECT_LT(high, early);
  EXPECT_LT(early, late);
  EXPECT_EQ(stop_server(server), 0);
}

// Servers joining and leaving a domain: 4 clients × 400 requests start against a-server
// alone, b-server joins while they run; every request is planned and solved by exactly one
// server (each request id appears once in the two request logs together), and b takes a
// share. Then a dies by SIGKILL mid-request: the call addressed to it times out, and the
// retry with the same id succeeds on b.
TEST(TwoServers, EachRequestIsSolvedOnceWhenServersJoinAndLeave) {
  const std::string dir = ::testing::TempDir() + "/snapplan-pair-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const pid_t a = spawn_server(pair_domain(), "a-server", dir + "/a.log");
  const KillAtExit guard_a{a};
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  auto calls = std::async(std::launch::async,
                          [&] { return call_concurrently(pair_domain(), "pair", 4, 400, problem); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const pid_t b = spawn_server(pair_domain(), "b-server", dir + "/b.log");
  const KillAtExit guard_b{b};
  const auto results = calls.get();
  EXPECT_EQ(std::count_if(results.begin(), results.end(), planned), 1600);
  EXPECT_NE(read_text(dir + "/b.log").find("request pair-"), std::string::npos);  // b joined and served

  // kill -9 mid-request: a-server is planning tests/support/problems/pillars.json (about 0.5 s of
  // search; its first incumbent came) when it dies; the call addressed to it reports a timeout, and the retry
  // with the same request id, to any server, is planned by b-server.
  const planner::Problem pillars =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/pillars.json").problem.value();
  client::Client client(pair_domain(), "failover");
  RunningSearch first(client, pillars, {.timeout = std::chrono::milliseconds(1500), .server_id = "a-server"});
  kill(a, SIGKILL);
  waitpid(a, nullptr, 0);
  const client::CallResult timed_out = first.final_reply();
  const std::string id = first.id;
  EXPECT_FALSE(timed_out.replied);
  EXPECT_NE(timed_out.error.find("within the timeout"), std::string::npos) << timed_out.error;
  const client::CallResult result = client.plan(pillars, {.timeout = std::chrono::milliseconds(120000),
                                                          .attempt_timeout = std::chrono::milliseconds(1000),
                                                          .deadline_s = 60.0,
                                                          .request_id = id});
  ASSERT_TRUE(result.replied && result.plan) << result.error;
  EXPECT_EQ(result.server_id, "b-server");
  // The same plan as offline (it clips a pillar between two of its 100 steps: status
  // collision, the trajectory kept for diagnosis).
  expect_same_trajectories(planner::plan_keyframes(pillars), *result.plan, "failover");
  EXPECT_EQ(stop_server(b), 0);
  EXPECT_EQ(read_text(dir + "/a.log").find("request " + id), std::string::npos);  // a died before replying

  const std::string logs = read_text(dir + "/a.log") + read_text(dir + "/b.log");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 400; ++r) {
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

// --client-rate 0.01 --client-burst 3: of 8 requests a client starts at once, 3 are planned and
// 5 answered `overloaded` naming the limit, before any work; another client is not limited by
// the first; a repeat of a planned request id is answered from the stored reply (it does not
// count). The rate is one token per 100 s so that no token comes back while the 8 arrive (at
// 1 per second a slow CI machine spread them over more than a second and planned 4).
TEST(SmallServer, ARateLimitedClientIsAnsweredOverloaded) {
  const std::string log = ::testing::TempDir() + "/snapplan-rate-" + std::to_string(getpid()) + ".log";
  const pid_t server = spawn_server(small_domain(), "rated", log, 2, 64, 100000,
                                    {"--client-rate", "0.01", "--client-burst", "3"});
  const KillAtExit guard{server};
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  client::Client hasty(small_domain(), "hasty"), other(small_domain(), "other");
  std::vector<std::future<client::CallResult>> calls;
  for (int r = 0; r < 8; ++r)
    calls.push_back(
        std::async(std::launch::async, [&] { return hasty.plan(problem, {.skip_feasibility = true}); }));
  int planned = 0, limited = 0;
  std::string planned_id;
  for (auto& call : calls) {
    const client::CallResult result = call.get();
    ASSERT_TRUE(result.replied) << result.error;
    if (result.plan && result.plan->ok()) ++planned, planned_id = result.request_id;
    if (result.status == idl::ReplyStatus::kOverloaded) {
      ++limited;
      EXPECT_NE(result.error.find("client hasty is over its rate limit"), std::string::npos) << result.error;
    }
  }
  EXPECT_EQ(planned, 3);
  EXPECT_EQ(limited, 5);
  EXPECT_TRUE(other.plan(problem, {.skip_feasibility = true}).plan);
  const client::CallResult repeat = hasty.plan(problem, {.request_id = planned_id, .skip_feasibility = true});
  EXPECT_TRUE(repeat.plan && repeat.plan->ok()) << repeat.error;
  EXPECT_EQ(stop_server(server), 0);
}

// A client that fails over cancels its request at the server it left, so that no request is
// solved twice: a-frozen, one worker busy with a long search, has the request queued when it
// is stopped (SIGSTOP: alive, silent). Once its status is older than the liveness bound, the
// client sends the request to b-fresh, which plans it, and cancels it at a-frozen. Resumed,
// a-frozen answers it `cancelled before it ran` instead of planning it again.
TEST(TwoServers, AClientThatFailsOverCancelsAtTheServerItLeft) {
  const std::string dir = ::testing::TempDir() + "/snapplan-frozen-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const pid_t a = spawn_server(pair_domain(), "a-frozen", dir + "/a.log", 1);
  const KillAtExit guard_a{a};
  const planner::Problem forest =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
  const planner::Problem small =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  client::Client busy(pair_domain(), "busy"), client(pair_domain(), "leaving");
  RunningSearch search(
      busy, forest,
      {.timeout = std::chrono::milliseconds(60000), .deadline_s = 40.0, .server_id = "a-frozen"});
  std::promise<client::CallResult> final_result;
  const std::string id = client.plan_async(
      small, {.timeout = std::chrono::milliseconds(30000), .attempt_timeout = std::chrono::milliseconds(500)},
      [&](const client::CallResult& reply) {
        if (reply.is_final) final_result.set_value(reply);
      });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // queued behind the search
  kill(a, SIGSTOP);
  const pid_t b = spawn_server(pair_domain(), "b-fresh", dir + "/b.log");
  const KillAtExit guard_b{b};
  const client::CallResult result = final_result.get_future().get();
  kill(a, SIGCONT);
  ASSERT_TRUE(result.replied && result.plan) << result.error;
  EXPECT_EQ(result.server_id, "b-fresh");
  busy.cancel(search.id);
  EXPECT_EQ(search.final_reply().status, idl::ReplyStatus::kCancelled);
  EXPECT_EQ(stop_server(a), 0);
  EXPECT_EQ(stop_server(b), 0);
  const std::string a_log = read_text(dir + "/a.log");
  const size_t at = a_log.find("request " + id);
  ASSERT_NE(at, std::string::npos) << a_log;
  const std::string line = a_log.substr(at, a_log.find('\n', at) - at);
  EXPECT_NE(line.find("status cancelled"), std::string::npos) << line;
  EXPECT_NE(read_text(dir + "/b.log").find("request " + id), std::string::npos);
}

// SIGTERM while a search runs: the request in flight gets a final `cancelled` reply and the
// server exits with code 0.
TEST(StoppingServer, SigtermCancelsTheRequestInFlightAndExitsCleanly) {
  const std::string log = ::testing::TempDir() + "/snapplan-stop-" + std::to_string(getpid()) + ".log";
  const pid_t server = spawn_server(stop_domain(), "stopping", log);
  const KillAtExit guard{server};
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_PROBLEMS_DIR "/forest.json").problem.value();
  client::Client client(stop_domain(), "stop");
  RunningSearch search(client, problem, {.timeout = std::chrono::milliseconds(10000), .deadline_s = 20.0});
  kill(server, SIGTERM);
  const client::CallResult result = search.final_reply();
  ASSERT_TRUE(result.replied) << result.error;
  EXPECT_EQ(result.status, idl::ReplyStatus::kCancelled);
  EXPECT_EQ(stop_server(server), 0) << read_text(log);
}

}  // namespace
}  // namespace snapplan
