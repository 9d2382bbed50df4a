#pragma once
// A snapplan-server child process for the service benchmarks (bench_service,
// stress_service) — or any other program they need in a process of its own (bench_service's
// echo): spawned with options, its stderr into a file, its resident memory read from /proc,
// stopped with SIGTERM or killed.
#include <sys/types.h>

#include <string>
#include <vector>

namespace snapplan::bench {

class ServerProcess {
 public:
  // snapplan-server --domain DOMAIN --server-id ID `options`, stderr into `log` (/dev/null).
  ServerProcess(uint32_t domain, const std::string& id, const std::vector<std::string>& options = {},
                const std::string& log = "/dev/null");
  // `command`: the program's path, then its arguments.
  explicit ServerProcess(std::vector<std::string> command, const std::string& log = "/dev/null");
  ~ServerProcess();  // killed if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  pid_t pid() const { return pid_; }
  double resident_mib() const;  // VmRSS; -1 when unknown
  void kill_now();              // SIGKILL, reaped
  bool stop();                  // SIGTERM; true when it exited with code 0

 private:
  pid_t pid_ = 0;
};

}  // namespace snapplan::bench
