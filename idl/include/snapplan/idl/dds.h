#pragma once
// The service's topics over the participant layer (participant.h), shared by the server
// and the client.
#include "snapplan.h"  // generated
#include "snapplan/idl/participant.h"

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace snapplan::idl {

// The service's four topics in a participant. Reliable, keep-last `depth`, volatile: the QoS
// of every service reader and writer — except ServerStatus's, which are transient-local
// (`durable`) so that a client joining late learns every live server at once.
struct ServiceTopics {
  explicit ServiceTopics(const Participant& participant);
  Entity request, reply, cancel, status;
};

// A replier's PlanReply writers, one per client, in the client's partition, made on first
// use. Transient-local with a short history, so that a reply written before the client's
// reader matched the new writer still reaches it. At most kMaxWriters, the least recently
// used dropped first; shared, so that a writer in use is not deleted under another thread.
class ReplyWriters {
 public:
  static constexpr size_t kMaxWriters = 256;
  // The replies each keeps for a reader that matches late: a client's first calls. Memory:
  // up to kMaxWriters × kHistory replies. (Unacknowledged replies to a matched reader are kept
  // until acknowledged regardless.)
  static constexpr int kHistory = 8;
  ReplyWriters(const Participant& participant, dds_entity_t reply_topic)
      : participant_(participant), topic_(reply_topic) {}
  std::shared_ptr<Entity> of(const std::string& client_id);

 private:
  struct Writer {
    std::shared_ptr<Entity> writer;
    long used = 0;
  };
  const Participant& participant_;
  dds_entity_t topic_;
  std::mutex mutex_;
  std::map<std::string, Writer> writers_;
  long uses_ = 0;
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
