// The DDS service end to end (issue 7's targets): round-trip latency of a small plan through
// a real snapplan-server process against a bare DDS echo of the same request and reply (a
// responder that answers with the prebuilt reply: no validation, no planning) — once inside
// this process, where Cyclone delivers without the loopback socket, and once in a process of
// its own, over the socket as the server is — and throughput with 1, 4 and 8 clients; then,
// optionally, the server's resident memory after 10³ requests and after `memory_requests`
// (8 clients). All on loopback.
//
// usage: bench_service [calls per client, default 300] [memory_requests, default 0: skip]
//        bench_service --echo DOMAIN   (the echo process it starts itself; SIGTERM stops it)
#include "server_process.h"
#include "snapplan/client/client.h"
#include "snapplan/idl/dds.h"
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace snapplan;
using Clock = std::chrono::steady_clock;

// Answers every request addressed to `id` with the given reply, ids filled in.
void echo(uint32_t domain, const std::string& id, const planner::Plan& plan, const std::atomic<bool>& stop) {
  idl::Participant participant(domain);
  const idl::ServiceTopics topics(participant);
  idl::Entity requests(
      idl::create_reader(participant, topics.request.get(), {.partition = idl::kEveryClientPartition}));
  idl::ReplyWriters replies(participant, topics.reply.get());
  idl::Entity status(idl::create_writer(participant, topics.status.get(), {.depth = 1, .durable = true}));
  idl::Sample<snapplan_msg_ServerStatus> alive(&snapplan_msg_ServerStatus_desc);
  alive->server_id = dds_string_dup(id.c_str());
  alive->version = dds_string_dup("echo");
  auto next_status = Clock::now();
  while (!stop) {
    if (Clock::now() >= next_status)
      dds_write(status.get(), alive.get()), next_status = Clock::now() + std::chrono::seconds(1);
    idl::take_each<snapplan_msg_PlanRequest>(requests.get(), [&](const snapplan_msg_PlanRequest& request) {
      if (!request.server_id || request.server_id != id) return;
      idl::Sample<snapplan_msg_PlanReply> reply(&snapplan_msg_PlanReply_desc);
      idl::fill_reply(plan, *reply);
      reply->request_id = dds_string_dup(request.request_id);
      reply->client_id = dds_string_dup(request.client_id);
      reply->server_id = dds_string_dup(id.c_str());
      reply->is_final = true;
      dds_write(replies.of(request.client_id)->get(), reply.get());
    });
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

struct Run {
  double median_us = 0, p99_us = 0, per_second = 0;
  int failures = 0;
};

// `clients` of the callers planning `calls` times each, side by side.
Run measure(std::vector<std::unique_ptr<client::Client>>& callers, const planner::Problem& problem,
            const std::string& server, int clients, int calls, bool skip_feasibility) {
  std::vector<std::vector<double>> latencies(clients);
  std::atomic<int> failures{0};
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      for (int r = 0; r < calls; ++r) {
        const auto t0 = Clock::now();
        const client::CallResult result =
            callers[c]->plan(problem, {.timeout = std::chrono::milliseconds(5000),
                                       .server_id = server,
                                       .skip_feasibility = skip_feasibility});
        latencies[c].push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
        if (!result.replied) ++failures;
      }
    });
  for (std::thread& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> all;
  for (const auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::sort(all.begin(), all.end());
  return {all[all.size() / 2], all[std::min(all.size() - 1, all.size() * 99 / 100)], all.size() / seconds,
          failures.load()};
}

// The same 8 clients (so that the server's discovery state does not change) planning until
// `total` requests have been answered in all.
void load(std::vector<std::unique_ptr<client::Client>>& clients, const planner::Problem& problem,
          long total) {
  std::atomic<long> sent{0};
  std::vector<std::thread> threads;
  for (auto& caller : clients)
    threads.emplace_back([&] {
      while (sent++ < total) caller->plan(problem, {.server_id = "server"});
    });
  for (std::thread& t : threads) t.join();
}

std::atomic<bool> echo_stopped{false};

}  // namespace

int main(int argc, char** argv) {
  const planner::Problem problem =
      planner::read_problem_file(SNAPPLAN_EXAMPLES_DIR "/three_keyframes.json").problem.value();
  const planner::Plan plan = planner::plan_keyframes(problem);
  if (argc == 3 && std::string(argv[1]) == "--echo") {
    std::signal(SIGTERM, [](int) { echo_stopped = true; });
    echo(static_cast<uint32_t>(std::atoi(argv[2])), "echo-process", plan, echo_stopped);
    return 0;
  }
  const int calls = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  const long memory_requests = argc > 2 ? std::atol(argv[2]) : 0;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const uint32_t domain = 220 + static_cast<uint32_t>(getpid() % 12);

  bench::ServerProcess server(domain, "server", {"--workers", "2"});
  // The callers of every measurement, made once: a new client is new endpoints for every
  // server to discover, which would fall on the measurement that made it.
  std::vector<std::unique_ptr<client::Client>> callers;
  for (int c = 0; c < 8; ++c)
    callers.push_back(std::make_unique<client::Client>(domain, "bench-" + std::to_string(c)));
  std::printf("%-16s %8s %12s %12s %14s %9s\n", "target", "clients", "median_us", "p99_us", "requests/s",
              "failures");
  // Each target after an untimed round with every caller (its first requests pay for its
  // heap and for discovering the callers, which would otherwise fall on whichever
  // measurement came first). An echo runs only while it is measured: it polls, and would
  // take CPU from the others.
  auto measure_all = [&](const std::string& target, bool skip_feasibility) {
    const std::string server_id = target.rfind("server", 0) == 0 ? "server" : target;
    measure(callers, problem, server_id, 8, std::max(calls / 4, 1), skip_feasibility);
    for (int clients : {1, 4, 8}) {
      const Run run = measure(callers, problem, server_id, clients, calls, skip_feasibility);
      std::printf("%-16s %8d %12.1f %12.1f %14.0f %9d\n", target.c_str(), clients, run.median_us, run.p99_us,
                  run.per_second, run.failures);
    }
  };
  {
    std::atomic<bool> stop{false};
    std::thread responder([&] { echo(domain, "echo", plan, stop); });
    measure_all("echo", false);
    stop = true;
    responder.join();
  }
  {
    bench::ServerProcess echo_process({"/proc/self/exe", "--echo", std::to_string(domain)});
    measure_all("echo-process", false);
    echo_process.stop();
  }
  // The server with its feasibility report (the default) and without (skip_feasibility).
  measure_all("server", false);
  measure_all("server-no-report", true);
  if (memory_requests > 1000) {
    std::vector<std::unique_ptr<client::Client>> clients;
    for (int c = 0; c < 8; ++c)
      clients.push_back(std::make_unique<client::Client>(domain, "memory-" + std::to_string(c)));
    const double start = server.resident_mib();
    load(clients, problem, 1000);
    const double after_thousand = server.resident_mib();
    const auto t0 = Clock::now();
    load(clients, problem, memory_requests - 1000);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf(
        "server VmRSS: %.1f MiB at start, %.1f MiB after 1000 requests, %.1f MiB after %ld (%.0f "
        "requests/s)\n",
        start, after_thousand, server.resident_mib(), memory_requests, (memory_requests - 1000) / seconds);
  }
  return server.stop() ? 0 : 1;
}
