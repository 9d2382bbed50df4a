// The service under stress with real processes (issue 20): CLIENTS clients (one
// snapplan::client::Client each, on threads) send REQUESTS requests each to two
// snapplan-servers, a and b. One request in ten is malformed (a keyframe time before the
// one it follows) and must be answered `invalid`. When a third of all requests have ended,
// a is killed with SIGKILL; 2 s later it is started again under the same id.
//
// Each request must end in exactly one final reply: a plan for a good request, `invalid` for
// a malformed one, or a client-side timeout followed by a successful retry with the same id.
// An `overloaded` reply is retried with the same id too. The servers' request logs are then
// read: no request id may be answered twice by live servers (one answered by a just before
// the SIGKILL and again after it is counted apart: a's reply died with it). Server b's
// resident memory is sampled after 10 %, 50 % and 100 % of the requests.
//
// usage: stress_service [requests per client, default 10000] [clients, default 8]
// Exits 0 when every request got its one right final reply and none was solved twice.
#include "server_process.h"
#include "snapplan/client/client.h"
#include "snapplan/planner/io/problem_file.h"

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace snapplan;
using Clock = std::chrono::steady_clock;

struct Outcomes {
  std::atomic<long> planned{0}, invalid{0}, retried{0}, overloaded{0}, wrong{0}, lost{0}, ended{0};
};

// One request to its end: retried with the same id after a client-side timeout or an
// `overloaded` reply (at most 5 attempts). Counts how it ended.
void call(client::Client& client, const planner::Problem& problem, bool malformed, const std::string& id,
          Outcomes& outcomes) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    const client::CallResult result =
        client.plan(problem, {.timeout = std::chrono::milliseconds(10000),
                              .attempt_timeout = std::chrono::milliseconds(1000),
                              .request_id = id,
                              .skip_feasibility = true});
    if (!result.replied) {
      ++outcomes.retried;
      continue;
    }
    if (result.status == idl::ReplyStatus::kOverloaded) {
      ++outcomes.overloaded;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    const bool right = malformed ? result.status == idl::ReplyStatus::kInvalid
                                 : result.plan && result.status == idl::ReplyStatus::kOptimal;
    ++(right ? (malformed ? outcomes.invalid : outcomes.planned) : outcomes.wrong);
    if (!right)
      std::fprintf(stderr, "request %s: status %s (%s)\n", id.c_str(), idl::to_string(result.status).c_str(),
                   result.error.c_str());
    return;
  }
  ++outcomes.lost;
  std::fprintf(stderr, "request %s: no final reply in 5 attempts\n", id.c_str());
}

// Request r of client c: "s<c>-<r>" (appended in steps: GCC 12 warns falsely on the
// one-expression concatenation).
std::string request_id(int c, long r) {
  std::string id = "s";
  id += std::to_string(c);
  id += '-';
  id += std::to_string(r);
  return id;
}

// How many times each request id appears in a server's log ("request ID from CLIENT:").
std::map<std::string, int> answers(const std::string& path) {
  std::map<std::string, int> count;
  std::ifstream log(path);
  for (std::string line; std::getline(log, line);)
    if (line.rfind("request ", 0) == 0) ++count[line.substr(8, line.find(' ', 8) - 8)];
  return count;
}

}  // namespace

int main(int argc, char** argv) {
  const long per_client = argc > 1 ? std::max(1L, std::atol(argv[1])) : 10000;
  const int clients = argc > 2 ? std::max(1, std::atoi(argv[2])) : 8;
  const long total = per_client * clients;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const uint32_t domain = 200 + static_cast<uint32_t>(getpid() % 20);
  const std::string dir =
      std::filesystem::temp_directory_path() / ("snapplan-stress-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // a's first life logs into a.log, its second into a2.log.
  const std::string a_log = dir + "/a.log", a2_log = dir + "/a2.log", b_log = dir + "/b.log";
  const std::vector<std::string> options = {"--workers", "2", "--queue", "256"};
  auto a = std::make_unique<bench::ServerProcess>(domain, "a", options, a_log);
  bench::ServerProcess b(domain, "b", options, b_log);

  const planner::Problem good =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  planner::Problem bad = good;
  bad.vehicles[0].keyframes[1].time = -1.0;  // before the first keyframe: invalid
  std::vector<std::unique_ptr<client::Client>> callers;
  for (int c = 0; c < clients; ++c)
    callers.push_back(std::make_unique<client::Client>(domain, "stress-" + std::to_string(c)));

  Outcomes outcomes;
  std::mutex samples_mutex;
  std::vector<std::pair<long, double>> memory;  // (requests ended, b's MiB)
  std::atomic<bool> killed{false};
  std::thread killer;  // kills a and starts it again (set once, by the thread that got there)
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      for (long r = 0; r < per_client; ++r) {
        const bool malformed = r % 10 == 7;
        call(*callers[c], malformed ? bad : good, malformed, request_id(c, r), outcomes);
        const long ended = ++outcomes.ended;
        if (ended == total / 10 || ended == total / 2 || ended == total) {
          std::lock_guard lock(samples_mutex);
          memory.emplace_back(ended, b.resident_mib());
        }
        if (ended == total / 3 && !killed.exchange(true))
          killer = std::thread([&] {
            a->kill_now();
            std::printf("killed server a (SIGKILL) after %ld requests\n", total / 3);
            std::this_thread::sleep_for(std::chrono::seconds(2));
            a = std::make_unique<bench::ServerProcess>(domain, "a", options, a2_log);
            std::printf("started server a again\n");
          });
      }
    });
  for (std::thread& thread : threads) thread.join();
  if (killer.joinable()) killer.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  callers.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last log lines
  const bool a_stopped = a->stop(), b_stopped = b.stop();

  // Twice: answered twice by the live servers. Redone: answered by a before it was killed and
  // again by a live server — a's reply died with it (the client failed over only because no
  // final reply came), which a SIGKILL cannot avoid.
  const std::map<std::string, int> killed_log = answers(a_log), live[] = {answers(a2_log), answers(b_log)};
  long twice = 0, redone = 0, unlogged = 0;
  for (int c = 0; c < clients; ++c)
    for (long r = 0; r < per_client; ++r) {
      const std::string id = request_id(c, r);
      int by_killed = 0, by_live = 0;
      if (const auto found = killed_log.find(id); found != killed_log.end()) by_killed = found->second;
      for (const auto& log : live)
        if (const auto found = log.find(id); found != log.end()) by_live += found->second;
      unlogged += by_killed + by_live == 0;
      twice += by_killed > 1 || by_live > 1;
      redone += by_killed > 0 && by_live > 0;
    }
  std::printf("%d clients x %ld requests = %ld in %.1f s (%.0f requests/s)\n", clients, per_client, total,
              seconds, total / seconds);
  std::printf(
      "planned %ld, invalid (malformed) %ld, wrong %ld, lost %ld; client-side timeouts retried %ld, "
      "overloaded retried %ld\n",
      outcomes.planned.load(), outcomes.invalid.load(), outcomes.wrong.load(), outcomes.lost.load(),
      outcomes.retried.load(), outcomes.overloaded.load());
  std::printf(
      "request ids answered twice by live servers: %ld; answered by a before its SIGKILL and again "
      "after (its reply lost with it): %ld; never logged: %ld\n",
      twice, redone, unlogged);
  for (const auto& [ended, mib] : memory)
    std::printf("server b VmRSS after %ld requests: %.1f MiB\n", ended, mib);
  std::printf("servers stopped cleanly: a %s, b %s\n", a_stopped ? "yes" : "no", b_stopped ? "yes" : "no");
  std::filesystem::remove_all(dir);
  const bool right = outcomes.wrong == 0 && outcomes.lost == 0 && twice == 0 && unlogged == 0 &&
                     outcomes.planned + outcomes.invalid == total && a_stopped && b_stopped;
  return right ? 0 : 1;
}
