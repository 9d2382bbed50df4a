#pragma once
// The service's topics over the participant layer (participant.h), shared by the server
// and the client.
#include "snapplan.h"  // generated
#include "snapplan/idl/participant.h"

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>

namespace snapplan::idl {

// The service's four topics in a participant. Reliable, keep-last `depth`, volatile: the QoS
// of every service reader and writer — except ServerStatus's, which are transient-local
// (`durable`) so that a client joining late learns every live server at once.
struct ServiceTopics {
  explicit ServiceTopics(const Participant& participant);
  Entity request, reply, cancel, status;
};

// What a participant knows of the live servers, from ServerStatus: a server counts as live
// while its status is younger than kServerLiveness (it publishes every second).
inline constexpr std::chrono::milliseconds kServerLiveness{3000};
struct ServerView {
  std::string id;
  double load = 0.0;
  int queue_length = 0, capacity = 0;
  std::chrono::steady_clock::time_point seen;
};

}  // namespace snapplan::idl
