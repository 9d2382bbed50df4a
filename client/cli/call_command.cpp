#include "call_command.h"

#include "snapplan/client/client.h"
#include "snapplan/planner/io/output_file.h"

#include <unistd.h>
#include <chrono>
#include <future>
#include <iostream>
#include <memory>
#include <optional>

namespace snapplan::cli {

using namespace snapplan::planner;

namespace {

struct CallArguments {
  std::string problem_path, output = "-";
  uint32_t domain = 0;
  double deadline = 0.0, timeout = 30.0;
  bool stream = false, require_feasible = false;
  double fit_margin = 0.0;
  std::string client_id, security_dir, identity = "client";
};

// The client id: the one given, else one of this process (under the identity with security).
std::string client_id_of(const CallArguments& a) {
  if (!a.client_id.empty()) return a.client_id;
  const std::string call = "call-" + std::to_string(getpid());
  return a.security_dir.empty() ? "snapplan-" + call : a.identity + "/" + call;
}

// Plans through a snapplan-server; the plan file is the one the server wrote for the reply
// (the file `snapplan plan` writes; timings aside, the same text). With `stream`, every
// better incumbent of the obstacle search is reported on stderr as it arrives.
int run_call(const CallArguments& a) {
  const std::string& problem_path = a.problem_path;
  const std::string& output = a.output;
  const ProblemReadResult read = read_problem_input(problem_path);
  if (!read.problem) {
    print_errors(problem_path, read.errors);
    return kExitInvalidInput;
  }
  std::optional<snapplan::client::Client> connected;
  try {  // a client id the service cannot take, or DDS (Security) refusing it: not a defect
    connected.emplace(a.domain, client_id_of(a),
                      a.security_dir.empty()
                          ? std::nullopt
                          : std::optional(idl::Security::in_directory(a.security_dir, a.identity)));
  } catch (const std::exception& e) {
    std::cerr << problem_path << ": cannot call the service: " << e.what() << "\n";
    return kExitSolveFailed;
  }
  snapplan::client::Client& client = *connected;
  std::promise<snapplan::client::CallResult> final_result;
  client.plan_async(*read.problem,
                    {.timeout = std::chrono::milliseconds(static_cast<long>(a.timeout * 1e3)),
                     .deadline_s = a.deadline,
                     .stream = a.stream,
                     .include_plan_file = true,
                     .require_feasible = a.require_feasible,
                     .fit_margin = a.fit_margin},
                    [&](const snapplan::client::CallResult& reply) {
                      if (reply.is_final) return final_result.set_value(reply);
                      std::cerr << "incumbent " << reply.incumbent << ": cost " << reply.plan->cost
                                << ", bound " << reply.bound << ", gap " << 100.0 * reply.gap << "% ("
                                << reply.plan->message << ")\n";
                    });
  const snapplan::client::CallResult result = final_result.get_future().get();
  if (!result.replied) {
    std::cerr << problem_path << ": " << result.error << "\n";
    return kExitSolveFailed;
  }
  if (!result.plan) {
    std::cerr << problem_path << ": server " << result.server_id << " replied status "
              << snapplan::idl::to_string(result.status) << ": " << result.error << "\n";
    return kExitSolveFailed;
  }
  const Plan& plan = *result.plan;
  if (plan.vehicles.empty() && plan.status == PlanStatus::kTimeout) {  // before any plan
    std::cerr << problem_path << ": " << to_string(plan.status) << ": " << plan.message << " (server "
              << result.server_id << ")\n";
    return kExitSolveFailed;
  }
  if (plan.status == PlanStatus::kInvalid) {
    print_errors(problem_path + " (server " + result.server_id + ")", plan.errors);
    return kExitInvalidInput;
  }
  if (result.plan_file.empty()) {  // no trajectory: the reason
    std::cerr << problem_path << ": " << plan.brief() << " (server " << result.server_id << ")\n";
    return kExitSolveFailed;
  }
  if (!write_output(output, result.plan_file)) return kExitOutputFailed;
  // The summary `snapplan plan` prints, from the file the server wrote.
  const PlanReadResult written = read_plan_text(result.plan_file);
  const bool ok = plan.ok();  // unsafe and collision plans are written for diagnosis, exit 3 (unflyable: 6)
  std::ostream& log = output == "-" || !ok ? std::cerr : std::cout;
  log << (written.plan ? written.plan->report() : plan.brief() + "\n");
  log << "  planned by server " << result.server_id;
  if (output != "-") log << ", wrote " << output;
  log << "\n";
  return ok ? 0 : plan.status == PlanStatus::kUnflyable ? kExitNotFlyable : kExitSolveFailed;
}

}  // namespace

Command add_call_command(CLI::App& app) {
  auto a = std::make_shared<CallArguments>();
  CLI::App* call = app.add_subcommand(
      "call",
      "Plan a problem file through a snapplan-server on DDS (loopback-only unless CYCLONEDDS_URI is set)");
  call->add_option("problem", a->problem_path, "problem file; - for stdin")->required();
  call->add_option("-o,--output", a->output, "plan file to write; - for stdout")->capture_default_str();
  call->add_option("-d,--domain", a->domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  call->add_option("--deadline", a->deadline, "seconds the server may take (0: its default)")
      ->check(CLI::NonNegativeNumber);
  call->add_option("--timeout", a->timeout, "seconds to wait for the final reply, retries included")
      ->check(kPositive)
      ->capture_default_str();
  call->add_flag("--stream", a->stream, "report each better incumbent of the obstacle search as it arrives");
  add_fit_limits_option(*call, a->fit_margin);
  call->add_option(
      "--client-id", a->client_id,
      "this client's id (letters, digits, _ . - /); default snapplan-call-PID, or IDENTITY/call-PID "
      "with --security");
  call->add_option("--security", a->security_dir,
                   "DDS Security: a directory as scripts/make-security.sh makes (docs/security.md)")
      ->check(CLI::ExistingDirectory);
  call->add_option("--identity", a->identity, "with --security: the identity's name in that directory")
      ->capture_default_str();
  call->add_flag("--require-feasible", a->require_feasible,
                 "a plan the vehicle cannot be shown to fly is status unflyable, exit 6 (as for plan)");
  return {call, [a] { return run_call(*a); }};
}

}  // namespace snapplan::cli
