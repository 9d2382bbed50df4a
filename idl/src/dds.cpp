#include "snapplan/idl/dds.h"

#include <algorithm>

namespace snapplan::idl {

ServiceTopics::ServiceTopics(const Participant& participant)
    : request(create_topic(participant, &snapplan_msg_PlanRequest_desc, kRequestTopic)),
      reply(create_topic(participant, &snapplan_msg_PlanReply_desc, kReplyTopic)),
      cancel(create_topic(participant, &snapplan_msg_CancelRequest_desc, kCancelTopic)),
      status(create_topic(participant, &snapplan_msg_ServerStatus_desc, kStatusTopic)) {}

std::shared_ptr<Entity> ReplyWriters::of(const std::string& client_id) {
  std::lock_guard lock(mutex_);
  auto found = writers_.find(client_id);
  if (found == writers_.end()) {
    if (writers_.size() >= kMaxWriters)
      writers_.erase(std::min_element(writers_.begin(), writers_.end(), [](const auto& a, const auto& b) {
        return a.second.used < b.second.used;
      }));
    auto writer = std::make_shared<Entity>(
        create_writer(participant_, topic_,
                      {.depth = kHistory, .durable = true, .partition = client_partition(client_id)}));
    found = writers_.emplace(client_id, Writer{std::move(writer), 0}).first;
  }
  found->second.used = ++uses_;
  return found->second.writer;
}

}  // namespace snapplan::idl
