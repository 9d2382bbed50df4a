#include "snapplan/bench/measurement.h"

#include "record_json.h"
#include "snapplan/client/client.h"
#include "snapplan/planner/keyframe_planner.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

namespace snapplan::bench {

namespace {

using planner::Plan;
using planner::PlanStatus;

bool has_trajectory(const std::string& status) {
  return status == "optimal" || status == "feasible" || status == "timeout";
}

// The search whose numbers a run reports: the team's when it was planned jointly, else the
// only vehicle's (several vehicles planned on their own: nodes summed, the rest left out).
const planner::ObstacleSearch* reported_search(const Plan& plan) {
  if (plan.team && plan.team->search) return &*plan.team->search;
  if (plan.vehicles.size() == 1 && plan.vehicles.front().obstacle_search)
    return &*plan.vehicles.front().obstacle_search;
  return nullptr;
}

void add_search(const Plan& plan, const planner::Problem& problem, RunRecord& record) {
  long nodes = 0;
  bool searched = false;
  for (const planner::VehiclePlan& vehicle : plan.vehicles)
    if (vehicle.obstacle_search) nodes += vehicle.obstacle_search->nodes, searched = true;
  if (plan.team && plan.team->search) nodes += plan.team->search->nodes, searched = true;
  if (!searched) return;
  record.nodes = nodes;
  record.n_k = problem.collision.steps_per_segment;
  if (const planner::ObstacleSearch* search = reported_search(plan)) {
    record.n_c = search->n_c;
    record.n_b = search->n_b;
    record.t1_s = search->time_to_first_s;
    record.t_opt_s = search->time_s;
    record.gap = search->gap;
  }
}

// The worst verdict over the vehicles and the largest speed and tilt.
void add_feasibility(const Plan& plan, RunRecord& record) {
  for (const planner::VehiclePlan& vehicle : plan.vehicles) {
    if (!vehicle.feasibility) continue;
    const planner::FeasibilityReport& report = *vehicle.feasibility;
    if (!record.verdict || report.verdict == planner::Verdict::kInfeasible ||
        (report.verdict == planner::Verdict::kUndetermined && *record.verdict == "feasible"))
      record.verdict = std::string(planner::to_string(report.verdict));
    if (const planner::Peak* speed = report.find("speed"))
      record.peak_speed = std::max(record.peak_speed.value_or(0.0), speed->value);
    if (const planner::Peak* tilt = report.find("tilt"))
      record.peak_tilt_deg = std::max(record.peak_tilt_deg.value_or(0.0), tilt->value * 180.0 / M_PI);
  }
}

// Reads everything the child writes until it closes the pipe or `deadline` passes.
bool read_until(int fd, std::chrono::steady_clock::time_point deadline, std::string& text) {
  char buffer[65536];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd pending{fd, POLLIN, 0};
    const int ready = poll(&pending, 1, static_cast<int>(std::min<long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) return false;
    if (ready <= 0) continue;
    const ssize_t got = read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return true;  // the child closed its end
    text.append(buffer, static_cast<size_t>(got));
  }
}

void write_all(int fd, const std::string& text) {
  for (size_t done = 0; done < text.size();) {
    const ssize_t wrote = write(fd, text.data() + done, text.size() - done);
    if (wrote < 0 && errno == EINTR) continue;
    if (wrote <= 0) return;
    done += static_cast<size_t>(wrote);
  }
}

// The child: plan, send the record, exit without running the parent's destructors.
[[noreturn]] void plan_in_child(const BenchCase& bench_case, const MeasureOptions& options, int fd) {
  std::string text;
  try {
    planner::PlanOptions plan_options = options.plan;
    plan_options.feasibility = bench_case.feasibility;
    const Plan plan = planner::KeyframePlanner(plan_options).plan(*bench_case.problem);
    text = record_json(record_of(plan, *bench_case.problem)).dump();
  } catch (const std::exception& e) {
    RunRecord record;
    record.status = "crashed";
    record.message = std::string("exception: ") + e.what();
    text = record_json(record).dump();
  }
  write_all(fd, text);
  close(fd);
  _exit(0);
}

RunRecord run_once(const BenchCase& bench_case, const MeasureOptions& options) {
  RunRecord failed;
  int fds[2];
  if (pipe(fds) != 0) {
    failed.status = "crashed";
    failed.message = std::string("pipe: ") + std::strerror(errno);
    return failed;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    plan_in_child(bench_case, options, fds[1]);
  }
  close(fds[1]);
  if (pid < 0) {
    close(fds[0]);
    failed.status = "crashed";
    failed.message = std::string("fork: ") + std::strerror(errno);
    return failed;
  }
  std::string text;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(options.case_timeout_s));
  const bool finished = read_until(fds[0], deadline, text);
  close(fds[0]);
  if (!finished) kill(pid, SIGKILL);
  int wait_status = 0;
  rusage usage{};
  wait4(pid, &wait_status, 0, &usage);
  if (!finished) {
    failed.status = "hung";
    std::ostringstream message;
    message << "still planning after " << options.case_timeout_s << " s (--case-timeout): killed";
    failed.message = message.str();
  } else if (WIFSIGNALED(wait_status) || text.empty()) {
    failed.status = "crashed";
    failed.message = WIFSIGNALED(wait_status) ? std::string("signal ") + strsignal(WTERMSIG(wait_status))
                                              : "the child exited without a record";
  } else {
    const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
    if (parsed.is_discarded()) {
      failed.status = "crashed";
      failed.message = "the child's record is not JSON";
    } else {
      failed = record_from_json(parsed);
    }
  }
  failed.peak_rss_kb = usage.ru_maxrss;  // Linux: kilobytes
  return failed;
}

void summarise(CaseResult& result) {
  if (result.runs.empty()) return;
  result.status = result.runs.front().status;
  std::vector<double> totals, validation, build, solve, feasibility, clearance;
  for (const RunRecord& run : result.runs) {
    if (run.status != result.status) result.status = "mixed";
    totals.push_back(run.total_s);
    validation.push_back(run.validation_s);
    build.push_back(run.build_s);
    solve.push_back(run.solve_s);
    feasibility.push_back(run.feasibility_s);
    clearance.push_back(run.clearance_s);
    result.peak_rss_kb = std::max(result.peak_rss_kb, run.peak_rss_kb);
  }
  if (!has_trajectory(result.runs.front().status)) result.error = result.runs.front().message;
  result.total_s = Spread::of(totals);
  result.median_validation_s = Spread::of(validation).median;
  result.median_build_s = Spread::of(build).median;
  result.median_solve_s = Spread::of(solve).median;
  result.median_feasibility_s = Spread::of(feasibility).median;
  result.median_clearance_s = Spread::of(clearance).median;
}

CaseResult result_for(const BenchCase& bench_case) {
  CaseResult result;
  result.name = bench_case.name;
  result.figure = bench_case.figure;
  result.family = bench_case.family;
  result.size = bench_case.size;
  result.source = bench_case.source.string();
  result.thesis = bench_case.thesis;
  if (!bench_case.problem) {
    result.status = bench_case.error.rfind("missing", 0) == 0 ? "missing" : "invalid";
    result.error = bench_case.error;
  }
  return result;
}

}  // namespace

Spread Spread::of(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  const double median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return {values.front(), median, values.back()};
}

bool CaseResult::planned() const { return has_trajectory(status); }

RunRecord record_of(const Plan& plan, const planner::Problem& problem) {
  RunRecord record;
  record.status = std::string(planner::to_string(plan.status));
  record.message = plan.message;
  record.total_s = plan.solve_time_s;
  record.validation_s = plan.phases.validation_s;
  record.build_s = plan.phases.build_s;
  record.solve_s = plan.phases.solve_s;
  record.feasibility_s = plan.phases.feasibility_s;
  record.clearance_s = plan.phases.clearance_s;
  record.qp_iterations = plan.statistics.qp_iterations;
  record.n_q = static_cast<double>(problem.vehicles.size());
  record.n_p = problem.basis.coefficients;
  if (!plan.vehicles.empty()) record.cost = plan.team ? plan.team->weighted_cost : plan.cost;
  for (const planner::VehiclePlan& vehicle : plan.vehicles)
    record.segments += static_cast<int>(vehicle.axes.front().segment_count());
  add_search(plan, problem, record);
  add_feasibility(plan, record);
  return record;
}

CaseResult measure_offline(const BenchCase& bench_case, const MeasureOptions& options,
                           const std::function<void(int)>& progress) {
  CaseResult result = result_for(bench_case);
  if (!bench_case.problem) return result;
  for (int run = 0; run < options.runs; ++run) {
    if (progress) progress(run);
    result.runs.push_back(run_once(bench_case, options));
    if (result.runs.back().status == "hung" || result.runs.back().status == "crashed")
      break;  // once is enough
  }
  summarise(result);
  return result;
}

void measure_service(const std::vector<BenchCase>& cases, uint32_t domain, int runs, double timeout_s,
                     std::vector<CaseResult>& results, const std::function<void(size_t, int)>& progress) {
  client::Client client(domain, "snapplan-bench-" + std::to_string(getpid()));
  for (size_t c = 0; c < cases.size(); ++c) {
    CaseResult& result = results[c];
    result.service_run = true;
    if (!cases[c].problem) {
      result.service_status = result.status;
      continue;
    }
    std::vector<double> round_trips;
    for (int run = 0; run < runs; ++run) {
      if (progress) progress(c, run);
      const auto start = std::chrono::steady_clock::now();
      const client::CallResult reply = client.plan(
          *cases[c].problem, {.timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1e3)),
                              .skip_feasibility = !cases[c].feasibility});
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!reply.replied) {
        result.service_status = "no reply";
        result.service_error = reply.error;
        break;
      }
      result.service_status =
          reply.plan ? std::string(planner::to_string(reply.plan->status)) : idl::to_string(reply.status);
      if (!reply.plan) result.service_error = reply.error;
      round_trips.push_back(elapsed);
    }
    result.round_trip_s = Spread::of(round_trips);
  }
}

}  // namespace snapplan::bench
